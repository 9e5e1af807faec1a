"""Which class each edge is drawn as from one view: the explicit-edges geometry shader's
decision (shaders/edges/edge_lines.geom), in numpy.

A silhouette is an edge that is not a border and whose two face normals face the eye on
opposite sides (the sign of n·v changes across it), with v taken at the edge's midpoint: the
eye minus the point under a perspective camera, the camera's backward axis under an
orthographic one. Otherwise an edge is the first of border, crease (or non-manifold), material
that it is and that is switched on. Degenerate edges carry zero normals (edges.py) and so face
neither way: never a silhouette, as on the GPU.
"""

from __future__ import annotations

import numpy as np

from ..meshes.edge_table import BORDER, CREASE, MATERIAL, NONMANIFOLD, EdgeTable
from .drawing import StrokeStyle, View

NOT_DRAWN = -1


def transform(
    points: np.ndarray, matrix: np.ndarray, offset: np.ndarray | None = None
) -> np.ndarray:
    """``points @ matrix.T + offset`` for (N, 3) points and an (R, 3) matrix, as R x 3 scaled
    adds: BLAS's threads turn a long, thin product into a wait on a busy machine (seen: 100x
    slower at 150 k rows under load), and the sums here are memory-bound anyway."""
    p = np.asarray(points, dtype=np.float64)
    out = p[:, :1] * matrix[:, 0] + p[:, 1:2] * matrix[:, 1] + p[:, 2:3] * matrix[:, 2]
    return out if offset is None else out + offset


def world_positions(positions: np.ndarray, view: View) -> np.ndarray:
    """(V, 3) float64 world positions of object-space ``positions``."""
    return transform(positions, view.model[:3, :3], view.model[:3, 3])


def classify(
    world: np.ndarray, table: EdgeTable, view: View, styles: tuple[StrokeStyle, ...]
) -> np.ndarray:
    """(E,) int8: each edge's class index (drawing.CLASSES), or NOT_DRAWN.

    ``world``: the mesh's world positions (``world_positions``). Edges with a non-finite end are
    not drawn (the GPU rows leave them out)."""
    enabled = [s.enabled for s in styles]
    finite = np.isfinite(world).all(axis=1)[table.edges].all(axis=1)
    facing = _facing(world, table.edges, table.normals, view)
    bits = table.classes
    border = (bits & int(BORDER)) != 0
    crease = (bits & int(CREASE | NONMANIFOLD)) != 0
    material = (bits & int(MATERIAL)) != 0
    kind = np.full(len(bits), NOT_DRAWN, dtype=np.int8)
    # Assigned lowest priority first, so each later (higher) rule overwrites.
    kind[material & enabled[3]] = 3
    kind[crease & enabled[2]] = 2
    kind[border & enabled[1]] = 1
    kind[~border & (facing[:, 0] != facing[:, 1]) & enabled[0]] = 0
    kind[~finite] = NOT_DRAWN
    return kind


def silhouette_outward(
    world: np.ndarray, table: EdgeTable, view: View, edge: np.ndarray
) -> np.ndarray:
    """(N, 2) unit vectors in output pixels (y down): the side of each silhouette edge that
    the GPU widens it to, toward where its back face's normal points on screen (the geometry
    shader's rule), so a silhouette stroke lies outside the outline as it does on screen."""
    m = view.proj @ view.view
    ends = world[table.edges[edge]]  # (N, 2, 3)
    clip = ends @ m[:, :3].T + m[:, 3]
    size = np.array([view.width, view.height], dtype=np.float64)
    screen = clip[:, :, :2] / clip[:, :, 3:4] * 0.5 * size
    along = screen[:, 1] - screen[:, 0]
    along[np.einsum("ij,ij->i", along, along) < 1e-12] = (1.0, 0.0)
    side = np.column_stack([-along[:, 1], along[:, 0]])
    side /= np.hypot(side[:, 0], side[:, 1])[:, None]
    facing = _facing(world, table.edges[edge], table.normals[edge], view)
    normals = table.normals[edge].astype(np.float64) @ np.linalg.inv(view.model[:3, :3])
    back = np.where(facing[:, :1], normals[:, 1], normals[:, 0])
    bn = (back @ m[:2, :3].T) * size
    sign = np.where(np.einsum("ij,ij->i", side, bn) >= 0.0, 1.0, -1.0)
    out = side * sign[:, None]
    out[:, 1] = -out[:, 1]  # window y up -> output y down
    return out


def _facing(world: np.ndarray, edges: np.ndarray, normals: np.ndarray, view: View) -> np.ndarray:
    """(N, 2) bool: whether each of the edges' two object-space face normals faces the eye,
    with v at the edge's midpoint. n_world · v = n · (Nᵀ v) for the normal matrix N, so v is
    taken into object space once per edge instead of moving both normals out. The shader
    normalises both; only signs matter here, and a zero normal faces neither way."""
    normal_matrix = np.linalg.inv(view.model[:3, :3]).T
    with np.errstate(invalid="ignore"):
        if view.orthographic:
            v = np.broadcast_to(-np.asarray(view.forward, dtype=np.float64), (len(edges), 3))
        else:
            v = view.eye - 0.5 * (world[edges[:, 0]] + world[edges[:, 1]])
        v_object = transform(v, normal_matrix.T).astype(np.float32)
        return np.einsum("eij,ej->ei", normals, v_object) > 0.0
