"""The Utah teapot, tessellated from Newell's 32 bicubic Bezier patches (see teapot_data.py)."""

from __future__ import annotations

import numpy as np

from .building import check_detail, finish, grid_faces
from .mesh import MeshData
from .teapot_data import TEAPOT_PATCHES, TEAPOT_VERTICES

# The data is z-up; ours is y-up. (x, y, z) -> (x, z, -y) is a proper rotation (-90° about X,
# determinant +1), so it keeps the winding. The spout ends up along +X, the handle along -X.
_Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def _bernstein(t: np.ndarray) -> np.ndarray:
    """(len(t), 4) cubic Bernstein basis."""
    s = 1.0 - t
    return np.stack([s**3, 3 * s * s * t, 3 * s * t * t, t**3], axis=-1)


def teapot(detail: int = 8) -> MeshData:
    """Tessellate each patch into detail x detail quads, weld the seams, fit the unit sphere.

    Not watertight by construction of the data: the lid sits inside the rim with a gap, and the
    spout and handle are open tubes pushed into the body, so the mesh has boundary loops there.
    The lid tip and the bottom centre are patch rows collapsed to one point; their degenerate
    triangles are dropped, so at detail d there are 32 * d * d * 2 - 8 * d triangles (52 at
    detail 1, where the spout-tip quads have collinear corners and go too).
    """
    n = check_detail(detail)
    control = np.asarray(TEAPOT_VERTICES, dtype=np.float64)[np.asarray(TEAPOT_PATCHES)]
    control = control.reshape(-1, 4, 4, 3) @ _Z_UP_TO_Y_UP.T  # (patch, row, column, xyz)
    basis = _bernstein(np.linspace(0.0, 1.0, n + 1))
    # S[p, i, j] = sum_rc B_r(v_i) B_c(u_j) P[p, r, c]: rows follow v, columns follow u.
    surface = np.einsum("ir,jc,prcx->pijx", basis, basis, control, optimize=True)

    # In this data set d/du x d/dv (column x row) is the outward side on every patch, so build
    # the grid transposed: grid_faces winds along d/d(first axis) x d/d(second axis).
    per_patch = (n + 1) ** 2
    cell = grid_faces(np.arange(per_patch).reshape(n + 1, n + 1).T)
    faces = np.concatenate([cell + p * per_patch for p in range(len(surface))])
    # Welding quantum in data units (the teapot is ~6.5 wide): fine enough that the rings round
    # the lid tip stay distinct even at the highest detail.
    return finish(surface.reshape(-1, 3), faces, "teapot", quantum=1e-7)
