"""The mesh preparation as it was before it was made near-linear, kept as
the reference the fast versions in server/render/meshes/geometry.py must reproduce: the
goldens were rendered with these results. Slow on purpose: every (corner, other corner of the
same vertex) pair, and a sort of 28-byte row keys."""

from __future__ import annotations

import math

import numpy as np

from server.render.meshes.geometry import corner_angles, face_normals
from server.render.meshes.mesh import MeshData, make_mesh


def reference_weld(mesh: MeshData, quantum: float | None = None) -> MeshData:
    """Merge vertices that round to the same ``quantum`` grid point (default: 1e-6 of the
    bounding-box size), drop triangles that collapse or have (near) zero area, and drop
    vertices no triangle uses any more."""
    pos = mesh.positions.astype(np.float64)
    if not len(pos):
        return mesh
    extent = float(np.ptp(pos, axis=0).max()) or 1.0
    keys = np.rint(pos / (quantum or extent * 1e-6)).astype(np.int64)
    # Group equal keys with a lexsort (about twice as fast as np.unique(axis=0) on big grids),
    # numbering welded vertices by first occurrence to keep the input's memory locality.
    order = np.lexsort(keys.T[::-1])
    sorted_keys = keys[order]
    starts = np.ones(len(keys), dtype=bool)
    starts[1:] = (sorted_keys[1:] != sorted_keys[:-1]).any(axis=1)
    first = order[starts]
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first)] = np.arange(len(first))
    inverse = np.empty(len(keys), dtype=np.int64)
    inverse[order] = rank[np.cumsum(starts) - 1]
    pos, tri = pos[np.sort(first)], inverse[mesh.faces]
    mat = mesh.face_material
    p = pos[tri]
    double_area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    distinct = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    keep = distinct & (double_area > 1e-12 * extent**2)
    tri, mat = tri[keep], mat[keep]
    used = np.zeros(len(pos), dtype=bool)
    used[tri] = True
    tri = (np.cumsum(used) - 1)[tri]
    return make_mesh(pos[used], tri, mat, mesh.material_names, mesh.name)


def reference_corner_normals(mesh: MeshData, angle_deg: float) -> np.ndarray:
    """Unit normal for each triangle corner, (F, 3, 3), split where faces differ > angle_deg."""
    unit, _ = face_normals(mesh)
    nfaces = len(mesh.faces)
    if angle_deg <= 0.0 or nfaces == 0:
        return np.repeat(unit[:, None, :], 3, axis=1)
    corner_face = np.repeat(np.arange(nfaces), 3)
    corner_vertex = mesh.faces.reshape(-1)
    order = np.argsort(corner_vertex, kind="stable")
    sorted_vertex = corner_vertex[order]
    starts = np.searchsorted(sorted_vertex, sorted_vertex, side="left")
    ends = np.searchsorted(sorted_vertex, sorted_vertex, side="right")
    degree = ends - starts
    # Every (corner, other corner of the same vertex) pair, in sorted order.
    me = np.repeat(np.arange(len(order)), degree)
    offset = np.arange(len(me)) - np.repeat(np.cumsum(degree) - degree, degree)
    other = starts[me] + offset
    f_me, f_other = corner_face[order[me]], corner_face[order[other]]
    if angle_deg < 180.0:
        close = (
            np.einsum("ij,ij->i", unit[f_me], unit[f_other])
            >= math.cos(math.radians(angle_deg)) - 1e-9
        )
        me, other, f_other = me[close], other[close], f_other[close]
    angle = corner_angles(mesh)[order[other]]
    acc = np.zeros((len(order), 3))
    for axis in range(3):
        acc[:, axis] = np.bincount(me, weights=unit[f_other, axis] * angle, minlength=len(order))
    normals = np.empty_like(acc)
    normals[order] = acc
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    fallback = unit[corner_face]
    normals = np.where(length > 0, normals / np.maximum(length, 1e-30), fallback)
    return normals.reshape(nfaces, 3, 3)


def reference_index_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distinct rows, uint32 indices into them, three per triangle): ``rows[i] == out[idx[i]]``.

    Corners that share a position, normal and material id become one vertex, shaded once: on
    llvmpipe vertex shading runs on one thread, and an unindexed 65k-triangle teapot spent
    ~5 ms a frame shading each smooth vertex six times. Distinct rows keep the order of their
    first use, so neighbouring triangles still fetch neighbouring vertices.
    """
    flat = np.ascontiguousarray(rows)
    keys = flat.view(np.dtype((np.void, flat.dtype.itemsize * flat.shape[1]))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # distinct ids by first use
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return flat[first[order]], rank[inverse.ravel()].astype(np.uint32)
