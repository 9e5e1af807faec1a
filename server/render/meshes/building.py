"""What every mesh builder shares (the primitives in builtin.py, the teapot in teapot.py): index
grids to triangles, welding and fitting, and the detail check.

Surfaces are built as index grids whose rows and columns follow two parameters (a, b) chosen so
that d/da x d/db points outwards; ``grid_faces`` then gives the right winding and a collapsed
row (a pole, a cap centre) just yields index-degenerate triangles that ``finish`` drops.
"""

from __future__ import annotations

import numpy as np

from .catalog import DETAIL_LIMITS
from .geometry import normalise, weld
from .mesh import MeshData, make_mesh


def grid_faces(idx: np.ndarray) -> np.ndarray:
    """Two triangles per cell of an (R, C) vertex-index grid, wound along d/drow x d/dcol."""
    a, b = idx[:-1, :-1], idx[1:, :-1]
    c, d = idx[1:, 1:], idx[:-1, 1:]
    tris = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=2)
    return tris.reshape(-1, 3)


def finish(
    positions: np.ndarray,
    faces: np.ndarray,
    name: str,
    face_material: np.ndarray | None = None,
    material_names: tuple[str, ...] | None = None,
    quantum: float = 1e-5,
    uv: np.ndarray | None = None,
) -> MeshData:
    """Weld by position (``quantum`` in the input's units), drop degenerate triangles, and fit
    the unit sphere. Fitting matters for odd segment counts (a 3-segment cylinder is not
    symmetric about the origin). ``uv``: per corner of ``faces``, (F, 3, 2), or None."""
    mesh = make_mesh(positions, faces, face_material, material_names, name, uv)
    return normalise(weld(mesh, quantum))


def grid_uv(rows: int, cols: int) -> np.ndarray:
    """Per-corner UVs of ``grid_faces`` over an (rows, cols) grid: u = column / (cols - 1),
    v = row / (rows - 1), in ``grid_faces``' triangle order (F, 3, 2)."""
    u, v = np.meshgrid(np.linspace(0.0, 1.0, cols), np.linspace(0.0, 1.0, rows))
    uv = np.stack([u, v], -1).reshape(-1, 2)
    return uv[grid_faces(np.arange(rows * cols).reshape(rows, cols))]


def check_detail(detail: int) -> int:
    """The detail as an int, or ValueError outside DETAIL_LIMITS (shared by every builder)."""
    if isinstance(detail, bool) or not isinstance(detail, int | np.integer):
        raise ValueError(f"detail must be an integer, got {detail!r}")
    lo, hi = DETAIL_LIMITS
    if not lo <= detail <= hi:
        raise ValueError(f"detail must be in [{lo}, {hi}], got {detail}")
    return int(detail)
