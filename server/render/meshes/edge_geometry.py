"""GPU rows for two inking methods, built from an EdgeTable (pure numpy, no GL).

*Explicit edge detection* (``edge_line_rows``): every edge once as a GL_LINES pair whose two
vertices carry both adjacent face normals and the edge's class bits, so one pass can decide in
the shader: silhouette where one normal faces the viewer and the other does not, crease where
the table says so (border edges have n2 = n1, so they are never silhouettes by that test).

*Edge expansion* (``expansion_rows``): every face moved out along its own FACE normal by the
line thickness (the shader adds ``offset * thickness`` to each position), with new geometry
that closes the gaps this opens: a quad per interior edge and a fan per vertex.

Primitives touching a non-finite position are left out of both (they would be undefined on the
GPU); everything else follows the table's rules (``edges.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .edges import EdgeTable
    from .mesh import MeshData

# position (3), n1 (3), n2 (3), class bits (1): two rows per edge.
EDGE_LINE_WIDTH = 10
# position (3), offset normal (3): three rows per triangle.
EXPANSION_WIDTH = 6


def _finite_vertices(mesh: MeshData) -> np.ndarray:
    return np.isfinite(mesh.positions).all(axis=1)


def edge_line_rows(mesh: MeshData, table: EdgeTable) -> np.ndarray:
    """(2 * E, 10) float32 GL_LINES rows, edge e at rows 2e and 2e + 1 in table order (edges
    with a non-finite end left out): position, the first face's unit normal, the second's
    (= the first's on a border), the EdgeClass bits as a float (exact: they are < 2**24)."""
    keep = _finite_vertices(mesh)[table.edges].all(axis=1)
    edges, normals = table.edges[keep], table.normals[keep]
    rows = np.empty((len(edges), 2, EDGE_LINE_WIDTH), dtype=np.float32)
    rows[:, :, 0:3] = mesh.positions[edges]
    rows[:, :, 3:6] = normals[:, None, 0]
    rows[:, :, 6:9] = normals[:, None, 1]
    rows[:, :, 9] = table.classes[keep][:, None]
    return rows.reshape(-1, EDGE_LINE_WIDTH)


def expansion_rows(mesh: MeshData, table: EdgeTable, fill_vertices: bool = True) -> np.ndarray:
    """(N, 6) float32 GL_TRIANGLES rows (position, offset normal) for edge expansion, in three
    runs, each wound counter-clockwise seen from OUTSIDE the offset surface:

    1. faces: every face with a normal, its three corners each carrying the face normal, in the
       mesh's own winding (3 rows per face, face order);
    2. quads: for every edge whose first two faces A and B both have a normal, two triangles
       joining the edge offset along n_A to the same edge offset along n_B (6 rows per edge,
       table order). With (u, v) = ``table.edges[e]``, the direction face A runs the edge, the
       quad is (v, n_A) (u, n_A) (u, n_B) and (v, n_A) (u, n_B) (v, n_B): it runs A's offset
       edge backwards and B's forwards, the opposite of each face, as two neighbours of one
       consistently wound surface do;
    3. fans (``fill_vertices``): for each vertex with k >= 3 faces around it, the k offset
       copies of the vertex (one per face normal), ordered by angle around the vertex normal
       and fanned into k - 2 triangles, counter-clockwise about the vertex normal. Ordering by
       angle assumes the faces around a vertex are star-shaped seen along its normal; where
       they are not, a fan may fold, which only adds ink within the thickness of the vertex.

    The faces, quads and fans thus form one closed, outward-wound offset shell around a closed
    mesh: draw it with the mesh's front-face convention (CCW) and front faces culled, so only
    the shell's back half is drawn and shows as an outline behind the mesh. On a concave edge
    the quad turns inside out and stays hidden behind the offset faces.
    """
    finite = _finite_vertices(mesh)
    positions, normal = mesh.positions, table.face_normal
    has_normal = normal.any(axis=1)
    parts = [_face_rows(positions, mesh.faces, normal, has_normal & finite[mesh.faces].all(1))]
    fa, fb = table.faces[:, 0], table.faces[:, 1]
    inner = (fb >= 0) & has_normal[fa] & has_normal[np.maximum(fb, 0)]
    inner &= finite[table.edges].all(axis=1)
    parts.append(_quad_rows(positions, table.edges[inner], normal[fa[inner]], normal[fb[inner]]))
    if fill_vertices:
        parts.append(_fan_rows(positions, mesh.faces, normal, has_normal, finite))
    return np.concatenate(parts)


def _face_rows(
    positions: np.ndarray, faces: np.ndarray, normal: np.ndarray, keep: np.ndarray
) -> np.ndarray:
    rows = np.empty((int(keep.sum()), 3, EXPANSION_WIDTH), dtype=np.float32)
    rows[:, :, 0:3] = positions[faces[keep]]
    rows[:, :, 3:6] = normal[keep][:, None, :]
    return rows.reshape(-1, EXPANSION_WIDTH)


def _quad_rows(
    positions: np.ndarray, edges: np.ndarray, na: np.ndarray, nb: np.ndarray
) -> np.ndarray:
    u, v = positions[edges[:, 0]], positions[edges[:, 1]]
    rows = np.empty((len(edges), 6, EXPANSION_WIDTH), dtype=np.float32)
    for k, (p, n) in enumerate(((v, na), (u, na), (u, nb), (v, na), (u, nb), (v, nb))):
        rows[:, k, 0:3], rows[:, k, 3:6] = p, n
    return rows.reshape(-1, EXPANSION_WIDTH)


def _fan_rows(
    positions: np.ndarray,
    faces: np.ndarray,
    normal: np.ndarray,
    has_normal: np.ndarray,
    finite: np.ndarray,
) -> np.ndarray:
    """Per vertex, a fan over the offset copies of it, ordered around its area-weighted
    normal (see ``expansion_rows``)."""
    face = np.flatnonzero(has_normal & finite[faces].all(axis=1))
    vertex = faces[face].reshape(-1)
    face = np.repeat(face, 3)
    if not len(vertex):
        return np.empty((0, EXPANSION_WIDTH), dtype=np.float32)
    pos = positions.astype(np.float64)
    centroid = pos[faces[face]].mean(axis=1)
    # The faces' normals weighted by their (doubled) area: the usual vertex normal.
    p = pos[faces[face]]
    weighted = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    vnormal = np.zeros((len(positions), 3))
    for axis in range(3):
        vnormal[:, axis] = np.bincount(vertex, weighted[:, axis], minlength=len(positions))
    vn = vnormal[vertex]
    # A tangent frame (t1, t2, n), right-handed, per corner: t1 from the axis least like n.
    axis = np.eye(3)[np.argmin(np.abs(vn), axis=1)]
    t1 = np.cross(vn, axis)
    t2 = np.cross(vn, t1)
    d = centroid - pos[vertex]
    angle = np.arctan2(np.einsum("ij,ij->i", d, t2), np.einsum("ij,ij->i", d, t1))
    order = np.lexsort((angle, vertex))
    vertex, face = vertex[order], face[order]
    starts = np.ones(len(vertex), dtype=bool)
    starts[1:] = vertex[1:] != vertex[:-1]
    group_start = np.maximum.accumulate(np.where(starts, np.arange(len(vertex)), 0))
    ends = np.ones(len(vertex), dtype=bool)
    ends[:-1] = starts[1:]
    # Corner j opens the fan triangle (first, j, j + 1) unless it is its group's first or last.
    j = np.flatnonzero(~starts & ~ends)
    tri_face = np.stack([face[group_start[j]], face[j], face[j + 1]], axis=1)
    rows = np.empty((len(j), 3, EXPANSION_WIDTH), dtype=np.float32)
    rows[:, :, 0:3] = positions[vertex[j]][:, None, :]
    rows[:, :, 3:6] = normal[tri_face]
    return rows.reshape(-1, EXPANSION_WIDTH)
