"""GPU rows for two inking methods, built from an EdgeTable (pure numpy, no GL).

*Explicit edge detection* (``edge_line_rows``): every edge once as a GL_LINES pair whose two
vertices carry both adjacent face normals and the edge's class bits, so one pass can decide in
the shader: silhouette where one normal faces the viewer and the other does not, crease where
the table says so (border edges have n2 = n1, so they are never silhouettes by that test and
are drawn by their BORDER bit; DEGENERATE edges carry zero normals and are neither).

*Edge expansion* (``expansion_geometry``, indexed; ``expansion_rows``, the same unindexed):
every face moved out along its own FACE normal by the line thickness (the shader adds
``offset * thickness`` to each position), with new geometry that closes the gaps this opens: a
quad per convex edge and a fan per vertex.

Primitives touching a non-finite position are left out of both (they would be undefined on the
GPU); everything else follows the table's rules (``edges.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .edge_table import EdgeTable
    from .mesh import MeshData

# position (3), n1 (3), n2 (3), class bits (1): two rows per edge.
EDGE_LINE_WIDTH = 10
# position (3), offset normal (3): three rows per triangle.
EXPANSION_WIDTH = 6
# An edge folding outward by less than this sine (0.0006°) is flat: float32 normals of two
# coplanar faces differ by about 1e-7.
CONVEX_SINE = 1e-5


def edge_line_rows(mesh: MeshData, table: EdgeTable) -> np.ndarray:
    """(2 * E, 10) float32 GL_LINES rows, edge e at rows 2e and 2e + 1 in table order (edges
    with a non-finite end left out): position, the first face's unit normal, the second's
    (= the first's on a border), the EdgeClass bits as a float (exact: they are < 2**24)."""
    keep = np.isfinite(mesh.positions).all(axis=1)[table.edges].all(axis=1)
    edges, normals = table.edges[keep], table.normals[keep]
    rows = np.empty((len(edges), 2, EDGE_LINE_WIDTH), dtype=np.float32)
    rows[:, :, 0:3] = mesh.positions[edges]
    rows[:, :, 3:6] = normals[:, None, 0]
    rows[:, :, 6:9] = normals[:, None, 1]
    rows[:, :, 9] = table.classes[keep][:, None]
    return rows.reshape(-1, EDGE_LINE_WIDTH)


def expansion_rows(mesh: MeshData, table: EdgeTable, fill_vertices: bool = True) -> np.ndarray:
    """(N, 6) float32 GL_TRIANGLES rows (position, offset normal) for edge expansion, three per
    triangle: ``expansion_geometry``'s rows expanded by its indices (same order and winding)."""
    rows, indices = expansion_geometry(mesh, table, fill_vertices)
    return rows[indices]


def expansion_geometry(
    mesh: MeshData, table: EdgeTable, fill_vertices: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Edge expansion as an indexed triangle list: (rows (3 * F', 6) float32, indices uint32).

    Every vertex of the new geometry is some face's corner moved along that face's normal, so
    the rows are just the face corners: row 3i + k is corner k of the i-th face with a normal
    (position, the face's unit normal as the offset), in face order. The indices run in three
    parts, each wound counter-clockwise seen from OUTSIDE the offset surface:

    1. faces: 3i, 3i + 1, 3i + 2 for each face with a normal, the mesh's own winding;
    2. quads: for every CONVEX edge whose first two faces A and B both have a normal, two
       triangles joining the edge offset along n_A to the same edge offset along n_B (6 indices
       per edge, table order). With (u, v) = ``table.edges[e]``, the direction face A runs the
       edge, the quad is (v, n_A) (u, n_A) (u, n_B) and (v, n_A) (u, n_B) (v, n_B): it runs A's
       offset edge backwards and B's forwards, the opposite of each face, as two neighbours of
       one consistently wound surface do. Only a convex edge opens a gap; at a concave (or
       flat) one the two offset faces cross, and its quad would come out inside out: facing
       away from the eye on a surface that faces it, in front of that surface, so drawn as ink
       where there is no silhouette. Those are left out;
    3. fans (``fill_vertices``): for each vertex with k >= 3 faces around it, the k offset
       copies of the vertex (one per face), ordered by angle around the sum of the faces'
       normals and fanned into k - 2 triangles, counter-clockwise about that normal; only those
       that face outward once offset (det(n_a, n_b, n_c) > 0) are kept. Around a convex vertex
       that is all of them; around a saddle or a valley the inverted ones lie inside the
       offset faces' overlap, like a concave edge's quad, and are left out.

    Faces, quads and fans thus form a closed, outward-wound offset shell around a closed
    convex mesh, and cover the offset surface's outside on any other: offset in 3D (the
    shader moves each corner along its normal by the width's worth of world units), draw it
    with the mesh's front-face convention (CCW) and front faces culled, so only the shell's
    back half is drawn; it lies behind the surface everywhere but beyond the silhouette, where
    it shows as the outline. Faces without a normal (degenerate, non-finite: see
    ``edges.py``) and their quads and fans are left out.
    """
    normal = table.face_normal
    drawn = normal.any(axis=1)  # a face with a normal has finite corners, by edges.py's rule
    face = np.flatnonzero(drawn)
    rank = np.cumsum(drawn) - 1  # face id -> its place among the drawn faces
    rows = np.empty((len(face), 3, EXPANSION_WIDTH), dtype=np.float32)
    rows[:, :, 0:3] = mesh.positions[mesh.faces[face]]
    rows[:, :, 3:6] = normal[face][:, None, :]
    parts = [np.arange(3 * len(face))]

    fa, fb = table.faces[:, 0], table.faces[:, 1]
    inner = (fb >= 0) & drawn[fa] & drawn[np.maximum(fb, 0)]
    inner[inner] = _convex(mesh, table, inner)
    fa, fb, (u, v) = fa[inner], fb[inner], table.edges[inner].T
    ua, va = _corner(mesh, rank, fa, u), _corner(mesh, rank, fa, v)
    ub, vb = _corner(mesh, rank, fb, u), _corner(mesh, rank, fb, v)
    parts.append(np.stack([va, ua, ub, va, ub, vb], axis=1).reshape(-1))
    if fill_vertices:
        parts.append(_fan_indices(mesh, face, normal))
    return rows.reshape(-1, EXPANSION_WIDTH), np.concatenate(parts).astype(np.uint32)


def _convex(mesh: MeshData, table: EdgeTable, edges: np.ndarray) -> np.ndarray:
    """For the ``edges`` (a mask), whether each folds outward by more than CONVEX_SINE: the
    sine of the angle between the normals, signed as n_A x n_B along the direction face A runs
    the edge. A concave or flat edge opens no gap (its faces' offset copies cross or meet)."""
    n = table.normals[edges].astype(np.float64)
    ends = mesh.positions[table.edges[edges]].astype(np.float64)
    run = ends[:, 1] - ends[:, 0]
    length = np.maximum(np.linalg.norm(run, axis=1), 1e-30)
    return np.einsum("ij,ij->i", np.cross(n[:, 0], n[:, 1]), run) / length > CONVEX_SINE


def _corner(mesh: MeshData, rank: np.ndarray, face: np.ndarray, vertex: np.ndarray) -> np.ndarray:
    """Row of ``vertex``'s corner in each ``face`` (the vertex is one of the face's three)."""
    return 3 * rank[face] + np.argmax(mesh.faces[face] == vertex[:, None], axis=1)


def _fan_indices(mesh: MeshData, face: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Fan triangles over each vertex's corners in the drawn ``face``s (rows 3i + k), ordered
    by angle around the vertex normal (see ``expansion_geometry``)."""
    if not len(face):
        return np.zeros(0, dtype=np.int64)
    tri = mesh.faces[face]
    corner = mesh.positions[tri]  # (G, 3, 3): each corner's position, in row order
    vertex = tri.reshape(-1)
    # The vertex normal n as the plain sum of its faces' unit normals (only a direction to turn
    # around is needed), and a right-handed tangent frame (t1, t2, n) per vertex, t1 from the
    # coordinate axis least like n.
    vn = np.zeros((mesh.vertex_count, 3))
    for axis in range(3):
        weights = np.repeat(normal[face, axis], 3)
        vn[:, axis] = np.bincount(vertex, weights, minlength=mesh.vertex_count)
    frame = np.empty((mesh.vertex_count, 2, 3), dtype=np.float32)
    frame[:, 0] = t1 = np.cross(vn, np.eye(3)[np.argmin(np.abs(vn), axis=1)])
    frame[:, 1] = np.cross(vn, t1)
    # Each corner's direction into its face (vertex to centroid), in the vertex's frame.
    inward = (corner.mean(axis=1, keepdims=True) - corner).reshape(-1, 3)
    xy = np.einsum("cij,cj->ci", frame[vertex], inward)
    angle = np.arctan2(xy[:, 1], xy[:, 0])
    # One sort by (vertex, angle): angle + pi lies in [0, 2pi] < 8, and float64 keeps both
    # apart for any vertex count under 2**32.
    order = np.argsort(vertex * 8.0 + (angle + np.pi))
    sorted_vertex = vertex[order]
    starts = np.ones(len(order), dtype=bool)
    starts[1:] = sorted_vertex[1:] != sorted_vertex[:-1]
    group_start = np.maximum.accumulate(np.where(starts, np.arange(len(order)), 0))
    ends = np.ones(len(order), dtype=bool)
    ends[:-1] = starts[1:]
    # Corner j opens the fan triangle (first, j, j + 1) unless it is its group's first or last;
    # ``order`` maps a sorted corner back to its row (corners are rows, face-major).
    j = np.flatnonzero(~starts & ~ends)
    fan = np.stack([order[group_start[j]], order[j], order[j + 1]], axis=1)
    # Offset by d, the triangle's corners are p + d n_a, p + d n_b, p + d n_c: it faces away
    # from p (outward) exactly when det(n_a, n_b, n_c) > 0. Around a vertex that is not
    # convex (a saddle, a valley) some come out inverted, inside the offset faces' overlap:
    # drawn, they would be ink on the surface, so they are left out.
    corner_normal = normal[face].astype(np.float64)[np.arange(len(face)).repeat(3)][fan]
    outward = np.linalg.det(corner_normal) > 0
    return fan[outward].reshape(-1)
