"""Mesh preprocessing: welding, normalising, normals, and the GPU vertex layout.

Smooth, flat and crease-split ("auto") normals are one computation: each triangle corner
averages the normals of the faces around its vertex whose normal lies within an angle of its
own face's normal (180° is smooth, 0° is flat). Faces are weighted by their angle at the
vertex, which makes the result independent of how a surface is triangulated (area weights
tilt a cube's corner normals toward the faces that happen to be split into more triangles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .mesh import MeshData, MeshError, make_mesh

# in_position (3), in_normal (3), in_material (1): one row per triangle corner.
VERTEX_FORMAT = "3f 3f 1f"
VERTEX_ATTRIBUTES = ("in_position", "in_normal", "in_material")
# A mesh with UVs adds in_uv (3): (u, v, 1); the 1 tells the shader the mesh has UVs (an
# attribute the buffer lacks reads GL's default (0, 0, 0), so a mesh without UVs reads 0).
UV_VERTEX_FORMAT = VERTEX_FORMAT + " 3f"
UV_VERTEX_ATTRIBUTES = (*VERTEX_ATTRIBUTES, "in_uv")


def row_layout(mesh: MeshData) -> tuple[str, tuple[str, ...]]:
    """The GPU row format and attribute names of ``mesh``'s shaded rows (``prepare``)."""
    if mesh.uv is None:
        return VERTEX_FORMAT, VERTEX_ATTRIBUTES
    return UV_VERTEX_FORMAT, UV_VERTEX_ATTRIBUTES


def weld(mesh: MeshData, quantum: float | None = None) -> MeshData:
    """Merge vertices that round to the same ``quantum`` grid point (default: 1e-6 of the
    bounding-box size), drop triangles that collapse or have (near) zero area, and drop
    vertices no triangle uses any more."""
    pos = mesh.positions.astype(np.float64)
    if not len(pos):
        return mesh
    extent = float(np.ptp(pos, axis=0).max()) or 1.0
    keys = np.rint(pos / (quantum or extent * 1e-6)).astype(np.int64)
    # Group equal keys by sorting, numbering welded vertices by first occurrence to keep the
    # input's memory locality. Sorting one packed int64 (when the grid fits 21 bits an axis,
    # as it does at the default quantum) is several times faster than a lexsort of three.
    order = _grid_order(keys)
    sorted_keys = keys[order]
    starts = np.ones(len(keys), dtype=bool)
    starts[1:] = (sorted_keys[1:] != sorted_keys[:-1]).any(axis=1)
    # The sort need not be stable: the earliest input vertex of each group is its minimum.
    first = np.minimum.reduceat(order, np.flatnonzero(starts))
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
    uv = None if mesh.uv is None else mesh.uv[keep]  # per corner: welding leaves them be
    used = np.zeros(len(pos), dtype=bool)
    used[tri] = True
    tri = (np.cumsum(used) - 1)[tri]
    return make_mesh(pos[used], tri, mat, mesh.material_names, mesh.name, uv)


def _grid_order(keys: np.ndarray) -> np.ndarray:
    """An order that sorts (N, 3) int64 grid keys lexicographically (not necessarily stable)."""
    shifted = keys - keys.min(axis=0)
    bits = int(shifted.max()).bit_length()
    if 3 * bits > 63:
        return np.lexsort(keys.T[::-1])
    packed = (shifted[:, 0] << (2 * bits)) | (shifted[:, 1] << bits) | shifted[:, 2]
    return np.argsort(packed)


def normalise(mesh: MeshData) -> MeshData:
    """Centre on the bounding-box centre and scale so the bounding sphere has radius 1."""
    pos = mesh.positions.astype(np.float64)
    if not len(pos):
        return mesh
    centre = (pos.min(axis=0) + pos.max(axis=0)) / 2.0
    radius = float(np.linalg.norm(pos - centre, axis=1).max()) or 1.0
    return make_mesh(
        (pos - centre) / radius,
        mesh.faces,
        mesh.face_material,
        mesh.material_names,
        mesh.name,
        mesh.uv,
    )


def face_normals(mesh: MeshData) -> tuple[np.ndarray, np.ndarray]:
    """(unit normals, area-weighted normals), both (F, 3) float64."""
    p = mesh.positions.astype(np.float64)[mesh.faces]
    weighted = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    length = np.linalg.norm(weighted, axis=1, keepdims=True)
    unit = np.divide(weighted, length, out=np.zeros_like(weighted), where=length > 0)
    return unit, weighted


def corner_angles(mesh: MeshData) -> np.ndarray:
    """Interior angle of each triangle corner, (F * 3,) radians, in face-corner order."""
    p = mesh.positions.astype(np.float64)[mesh.faces]
    out = np.empty((len(mesh.faces), 3))
    for k in range(3):
        a = p[:, (k + 1) % 3] - p[:, k]
        b = p[:, (k + 2) % 3] - p[:, k]
        cos = np.einsum("ij,ij->i", a, b) / np.maximum(
            np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-30
        )
        out[:, k] = np.arccos(np.clip(cos, -1.0, 1.0))
    return out.reshape(-1)


@dataclass(frozen=True)
class _Normals:
    """Corner normals in the form that keeps their sharing visible: ``shared[c]`` says corner c
    takes its vertex's normal (``vertex``, (V, 3)); the other corners' normals are ``own``, in
    corner order. Flat shading has no shared corners (``shared`` is None)."""

    shared: np.ndarray | None
    vertex: np.ndarray | None
    own: np.ndarray

    def corners(self, corner_vertex: np.ndarray) -> np.ndarray:
        if self.shared is None or self.vertex is None:
            return self.own
        out = np.empty((len(corner_vertex), 3))
        out[self.shared] = self.vertex[corner_vertex[self.shared]]
        out[~self.shared] = self.own
        return out


def _face_geometry(mesh: MeshData) -> tuple[np.ndarray, np.ndarray]:
    """(unit face normals (3, F), interior corner angles (F, 3)), float64.

    The same arithmetic as ``face_normals`` and ``corner_angles`` (normal = (p1 - p0) x
    (p2 - p0); angle = arccos of the normalised dot product), on per-axis columns, each edge
    computed once: on a million triangles the (N, 3) forms spend most of their time in
    strided reductions.
    """
    pos = np.ascontiguousarray(mesh.positions.astype(np.float64).T)
    faces = np.ascontiguousarray(mesh.faces.T)
    p = [[pos[a][faces[k]] for a in range(3)] for k in range(3)]
    edge = [[p[(k + 1) % 3][a] - p[k][a] for a in range(3)] for k in range(3)]
    u, v = edge[0], [-x for x in edge[2]]
    n = np.stack([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])
    length = np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    unit = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    edge_length = [np.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) for e in edge]
    angles = np.empty((len(mesh.faces), 3))
    for k in range(3):
        a, b = edge[k], edge[(k + 2) % 3]
        dot = -(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
        cos = dot / np.maximum(edge_length[k] * edge_length[(k + 2) % 3], 1e-30)
        angles[:, k] = np.arccos(np.clip(cos, -1.0, 1.0))
    return unit, angles


def _normals(mesh: MeshData, angle_deg: float) -> _Normals:
    """See ``corner_normals``; this is its computation."""
    unit, angles = _face_geometry(mesh)
    nfaces = len(mesh.faces)
    if angle_deg <= 0.0 or nfaces == 0:
        return _Normals(None, None, np.repeat(unit.T, 3, axis=0))
    corner_vertex = mesh.faces.reshape(-1).astype(np.intp)
    nverts = len(mesh.positions)
    # One angle-weighted sum per vertex: bincount over the corners, axis by axis.
    weighted = [(unit[a][:, None] * angles).reshape(-1) for a in range(3)]
    sums = np.stack([np.bincount(corner_vertex, w, minlength=nverts) for w in weighted], axis=1)
    length = np.sqrt((sums * sums).sum(axis=1))
    vertex = np.divide(sums, length[:, None], out=np.zeros_like(sums), where=length[:, None] > 0)
    split = np.zeros(nverts, dtype=bool)
    if angle_deg < 180.0:
        # The cone test: every face normal within half the angle of the vertex's normal means
        # any two are within the angle, so each corner's sum is the whole vertex's. The margin
        # keeps rounding from admitting a vertex the pairwise test would split.
        at = [vertex[:, a][corner_vertex] for a in range(3)]
        cone = sum(np.repeat(unit[a], 3) * at[a] for a in range(3))
        outside = cone < math.cos(math.radians(angle_deg) / 2.0) + 1e-12
        split[corner_vertex[outside]] = True
    shared = ~split[corner_vertex] & (length[corner_vertex] > 0)
    others = np.flatnonzero(~shared)
    own = unit.T[others // 3]  # the fallback: the corner's face normal
    at_split = split[corner_vertex[others]]
    if at_split.any():
        corners = others[at_split]
        sums_here = _pairwise_sums(
            corner_vertex[corners],
            unit.T[corners // 3],
            np.stack([w[corners] for w in weighted], axis=1),
            math.cos(math.radians(angle_deg)) - 1e-9,
        )
        size = np.sqrt((sums_here * sums_here).sum(axis=1))
        good = size > 0
        split_own = own[at_split]
        split_own[good] = sums_here[good] / size[good, None]
        own[at_split] = split_own
    return _Normals(shared, vertex, own)


def corner_normals(mesh: MeshData, angle_deg: float) -> np.ndarray:
    """Unit normal for each triangle corner, (F, 3, 3), split where faces differ > angle_deg.

    A corner's normal is the angle-weighted sum of the unit normals of the faces around its
    vertex whose normal is within ``angle_deg`` of its own face's (itself included); a corner
    whose sum is zero takes its face's normal. At 180° that is one sum per vertex; below, a
    vertex whose faces all lie in a cone of half that angle is also one sum (any two of them are
    within the angle), and only the corners of the other vertices (creases, corners, sharp
    features: few on most meshes) compare their faces pairwise.
    """
    parts = _normals(mesh, angle_deg)
    return parts.corners(mesh.faces.reshape(-1)).reshape(len(mesh.faces), 3, 3)


# Pairs of corners compared at split vertices: the sum of degree² over them. A 1 M-triangle mesh
# split everywhere (average degree 6) is ~21 M; this only stops a pathological fan (one vertex
# shared by a million triangles would be 10^12 pairs).
MAX_CREASE_PAIRS = 100_000_000


def _pairwise_sums(
    vertex: np.ndarray, unit: np.ndarray, weighted: np.ndarray, threshold: float
) -> np.ndarray:
    """For each corner (its vertex id, its face's unit normal, its weighted normal), the sum of
    ``weighted`` over the corners of the same vertex whose face normal has a dot product
    >= threshold with its own face's.

    Corners are grouped by vertex, groups ordered by size, largest first; step k pairs each
    corner with the one k places further round its group (cyclically), and the corners whose
    group has more than k members are a prefix: max-degree steps over shrinking slices, never
    all pairs in memory at once.
    """
    order = np.lexsort((vertex, -np.bincount(vertex)[vertex]))
    v = vertex[order]
    starts = np.flatnonzero(np.r_[True, v[1:] != v[:-1]])
    degree = np.diff(np.r_[starts, len(order)])
    if int((degree.astype(np.int64) ** 2).sum()) > MAX_CREASE_PAIRS:
        raise MeshError(
            f"a vertex is shared by {int(degree.max())} triangles, too many for crease-split "
            "normals; use normals 'smooth' or 'flat'"
        )
    base = np.repeat(starts, degree)
    size = np.repeat(degree, degree)
    place = np.arange(len(order)) - base
    own, contrib = unit[order], weighted[order]
    out = contrib.copy()  # k = 0: a corner always counts its own face
    # at_least[d]: corners whose group has d members or more (a prefix of the order)
    corners_by_degree = np.bincount(degree) * np.arange(int(degree.max()) + 1)
    at_least = np.cumsum(corners_by_degree[::-1])[::-1]
    for k in range(1, int(degree.max())):
        c = int(at_least[k + 1])
        other = base[:c] + (place[:c] + k) % size[:c]
        close = np.einsum("ij,ij->i", own[:c], own[other]) >= threshold
        out[:c] += contrib[other] * close[:, None]
    result = np.empty_like(out)
    result[order] = out
    return result


def prepare(mesh: MeshData, normals: str, crease_angle: float = 30.0) -> tuple[np.ndarray, ...]:
    """``index_rows(vertex_rows(mesh, normals, crease_angle))``, without building the rows of
    corners that are known to be equal: the corners of one vertex and material that share the
    vertex's normal are one candidate vertex, and only one row per candidate is deduplicated
    (candidates can still be equal, e.g. two vertices at one float32 position)."""
    angle = {"smooth": 180.0, "flat": 0.0, "auto": crease_angle}[normals]
    parts = _normals(mesh, angle)
    corner_vertex = mesh.faces.reshape(-1).astype(np.intp)
    if mesh.uv is not None:  # corners of one vertex may differ in UV: every corner a row
        return index_rows(_rows(mesh, parts.corners(corner_vertex)))
    if parts.shared is None or parts.vertex is None or not len(corner_vertex):
        return index_rows(_rows(mesh, parts.corners(corner_vertex)))
    n = len(corner_vertex)
    material = np.repeat(mesh.face_material.astype(np.intp), 3)
    nmat = int(material.max()) + 1
    span = len(mesh.positions) * nmat
    key = np.where(parts.shared, corner_vertex * nmat + material, span + np.arange(n))
    if span > 4 * n:  # a sparse key space: sort instead of a dense table
        _, key = np.unique(key, return_inverse=True)
        span = 0
    first = np.full(span + n, n)
    np.minimum.at(first, key, np.arange(n))
    reps = np.sort(first[first < n])  # each candidate's first corner, in order of first use
    group = np.empty(span + n, dtype=np.intp)
    group[key[reps]] = np.arange(len(reps))
    normal = parts.vertex[corner_vertex[reps]]
    alone = ~parts.shared[reps]
    normal[alone] = parts.own[np.searchsorted(np.flatnonzero(~parts.shared), reps[alone])]
    rows = np.empty((len(reps), 7), dtype=np.float32)
    rows[:, 0:3] = mesh.positions[corner_vertex[reps]]
    rows[:, 3:6] = normal
    rows[:, 6] = material[reps]
    vertices, indices = index_rows(rows)
    return vertices, indices[group[key]]


def _rows(mesh: MeshData, corner_n: np.ndarray) -> np.ndarray:
    width = 7 if mesh.uv is None else 10
    rows = np.empty((len(mesh.faces), 3, width), dtype=np.float32)
    rows[:, :, 0:3] = mesh.positions[mesh.faces]
    rows[:, :, 3:6] = corner_n.reshape(-1, 3, 3)
    rows[:, :, 6] = mesh.face_material[:, None]
    if mesh.uv is not None:
        rows[:, :, 7:9] = mesh.uv
        rows[:, :, 9] = 1.0
    return rows.reshape(-1, width)


def vertex_rows(mesh: MeshData, normals: str, crease_angle: float = 30.0) -> np.ndarray:
    """Interleaved float32 rows (position, normal, material id; then u, v, 1 where the mesh
    has UVs), three per triangle.

    One row per triangle corner, so that each face can carry its own material id and flat
    normal; ``index_rows`` then shares the corners that came out identical.
    """
    angle = {"smooth": 180.0, "flat": 0.0, "auto": crease_angle}[normals]
    return _rows(mesh, corner_normals(mesh, angle))


def index_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distinct rows, uint32 indices into them, three per triangle): ``rows[i] == out[idx[i]]``.

    Corners that share a position, normal and material id become one vertex, shaded once: on
    llvmpipe vertex shading runs on one thread, and an unindexed 65k-triangle teapot spent
    ~5 ms a frame shading each smooth vertex six times. Distinct rows keep the order of their
    first use, so neighbouring triangles still fetch neighbouring vertices.

    Rows are equal when their bytes are. They are grouped by a 64-bit hash of those bytes (one
    integer sort instead of a sort of 28-byte keys), and every row is checked against its
    group's first: a collision, vanishingly rare, takes the exact byte-key sort instead.
    """
    flat = np.ascontiguousarray(rows)
    if not len(flat):
        return flat, np.zeros(0, dtype=np.uint32)
    words = flat.view(np.uint32).reshape(len(flat), -1)
    hashes = _row_hash(words)
    order = np.argsort(hashes)
    sorted_hashes = hashes[order]
    starts = np.ones(len(order), dtype=bool)
    starts[1:] = sorted_hashes[1:] != sorted_hashes[:-1]
    first = np.minimum.reduceat(order, np.flatnonzero(starts))  # each group's first use
    group = np.empty(len(order), dtype=np.intp)
    group[order] = np.cumsum(starts) - 1
    if not np.array_equal(words, words[first[group]]):
        return _index_rows_exact(flat)
    by_use = np.argsort(first)
    rank = np.empty_like(by_use)
    rank[by_use] = np.arange(len(by_use))
    return flat[first[by_use]], rank[group].astype(np.uint32)


_HASH_MULTIPLIERS = np.array(
    [
        0x9E3779B97F4A7C15,
        0xC2B2AE3D27D4EB4F,
        0x165667B19E3779F9,
        0xD6E8FEB86659FD93,
        0xFF51AFD7ED558CCD,
        0xC4CEB9FE1A85EC53,
        0xA0761D6478BD642F,
        0xE7037ED1A0B428DB,
    ],
    dtype=np.uint64,
)


def _row_hash(words: np.ndarray) -> np.ndarray:
    """A 64-bit hash per row of uint32 words: multiply-xorshift over the words."""
    h = np.full(len(words), 0x243F6A8885A308D3, dtype=np.uint64)
    for k in range(words.shape[1]):
        h ^= words[:, k].astype(np.uint64) * _HASH_MULTIPLIERS[k % len(_HASH_MULTIPLIERS)]
        h ^= h >> np.uint64(29)
        h *= _HASH_MULTIPLIERS[(k + 3) % len(_HASH_MULTIPLIERS)]
    return h ^ (h >> np.uint64(32))


def _index_rows_exact(flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    keys = flat.view(np.dtype((np.void, flat.dtype.itemsize * flat.shape[1]))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # distinct ids by first use
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return flat[first[order]], rank[inverse.ravel()].astype(np.uint32)
