"""Edge preprocessing: the mesh's undirected edges, their faces and normals, and each edge's class.

Border, crease and material edges depend only on the mesh, so they are found once per (mesh,
crease angle) and cached; silhouettes depend on the view and are decided at draw time from the
two face normals stored here (see ``edge_geometry.py`` for the GPU rows built from this table).

The table works on the mesh as given: vertex ids index ``mesh.positions``. Pass the welded mesh
(the loaders and built-ins already weld; ``geometry.weld`` otherwise): a mesh with split
vertices shows every split as two border edges.

Rules for bad input (never an exception for any MeshData):

- *Non-manifold* edges (used by 3+ faces) get NONMANIFOLD and are always drawn as CREASE; their
  two normals are those of the first two faces using them, in face order.
- *Collapsed* faces (a vertex id repeated: a point or a segment) are skipped: they add no edge and
  are no edge's face.
- *Degenerate* faces (three distinct ids but (near) zero area, the same floor as ``weld``) and
  faces touching a non-finite position have no normal. An edge takes its other face's normal
  for them, so they never make a crease; an edge none of whose faces has a normal gets
  DEGENERATE, zero normals, and no CREASE (unless it is non-manifold).
- *T-junctions* (a vertex lying on another face's edge without splitting it) cannot be found
  from topology: both sides' edges come out as BORDER.
- Inconsistently wound neighbours (both faces run the edge the same way) are not flagged; the
  normals are taken as they are, so such an edge is usually a crease.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict

import numpy as np

from .edge_geometry import edge_line_rows, expansion_geometry, expansion_rows
from .edge_table import EdgeClass, EdgeTable
from .geometry import face_normals
from .mesh import MeshData

__all__ = [
    "clear_edge_cache",
    "edge_line_rows",
    "edge_table",
    "expansion_geometry",
    "expansion_rows",
]

DEFAULT_CREASE_ANGLE = 60.0
# A 1 M-triangle mesh's table is about 80 MB: bound the cache by entries and by bytes (the
# newest table always stays).
CACHE_SIZE = 16
CACHE_BYTES = 512 * 2**20
# Relative area floor of a face with a normal: the same as geometry.weld's (1e-12 of the
# squared bounding-box size, on twice the area).
AREA_FLOOR = 1e-12
# Folds within this much (in cosine) of the crease angle are not creases, so a fold of exactly
# the angle (a cube at 90°) does not flicker with float32 noise.
COSINE_MARGIN = 1e-6


_cache: OrderedDict[tuple[str, float], EdgeTable] = OrderedDict()
_cache_lock = threading.Lock()


def edge_table(mesh: MeshData, crease_angle: float = DEFAULT_CREASE_ANGLE) -> EdgeTable:
    """The mesh's EdgeTable for a crease angle θ in degrees, cached per (mesh digest, θ) in a
    small LRU.

    θ is the angle BETWEEN THE FACE NORMALS: an edge is a crease where n1·n2 < cos θ (60°, the
    lecture's default, marks a cube's 90° edges and no edge of a finely tessellated sphere). It
    is clamped to [0, 180]; a non-finite θ is the only ValueError. One pass of vectorised
    numpy: the 3F directed edges sorted by undirected key and grouped (about 0.5 s of CPU for
    1 M triangles on this machine).
    """
    angle = float(crease_angle)
    if not math.isfinite(angle):
        raise ValueError(f"crease angle must be a finite number of degrees, got {crease_angle}")
    angle = min(max(angle, 0.0), 180.0)
    key = (mesh.digest(), angle)
    with _cache_lock:
        hit = _cache.get(key)
        if hit is not None:
            _cache.move_to_end(key)
            return hit
    table = _build(mesh, angle)
    with _cache_lock:
        _cache[key] = table
        _cache.move_to_end(key)
        while len(_cache) > 1 and (
            len(_cache) > CACHE_SIZE or sum(t.nbytes for t in _cache.values()) > CACHE_BYTES
        ):
            _cache.popitem(last=False)
    return table


def clear_edge_cache() -> None:
    with _cache_lock:
        _cache.clear()


def face_normals_or_zero(mesh: MeshData) -> np.ndarray:
    """(F, 3) float64 unit face normals; zero for degenerate faces and non-finite positions."""
    with np.errstate(invalid="ignore", over="ignore"):  # inf positions: NaN normals, masked below
        unit, weighted = face_normals(mesh)
    pos = mesh.positions
    finite = np.isfinite(pos).all(axis=1)
    extent = (
        float(np.ptp(pos[finite] if not finite.all() else pos, axis=0).max())
        if finite.any()
        else 0.0
    )
    with np.errstate(invalid="ignore", over="ignore"):
        # face_normals zeroes NaN and zero-length normals; this adds weld's area floor and
        # catches infinite positions (whose normals come out NaN).
        square = np.einsum("ij,ij->i", weighted, weighted)
        ok = np.isfinite(unit).all(axis=1) & (square > (AREA_FLOOR * (extent or 1.0) ** 2) ** 2)
    unit[~ok] = 0.0
    return unit


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)  # shared through the cache
    return a


def _build(mesh: MeshData, angle: float) -> EdgeTable:
    tri = mesh.faces
    normal = face_normals_or_zero(mesh).astype(np.float32)
    has_normal = normal.any(axis=1)
    distinct = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    used = np.flatnonzero(distinct)
    if len(used) < len(tri):
        tri = tri[used]
    # Directed edges face-major (face i's three edges at 3i..3i+2): among the entries of one
    # undirected edge, a lower index is an earlier face, and faces[:, 0] is the lowest.
    a = tri.reshape(-1)
    b = tri[:, [1, 2, 0]].reshape(-1)
    lo, hi = np.minimum(a, b).astype(np.int64), np.maximum(a, b)
    key = lo * max(mesh.vertex_count, 1) + hi
    order = _sort_grouped(key)
    sorted_key = key[order]
    starts = np.ones(len(order), dtype=bool)
    starts[1:] = sorted_key[1:] != sorted_key[:-1]
    first = np.flatnonzero(starts)
    uses = np.diff(np.append(first, len(order))).astype(np.int32)
    lead = order[first]
    f0 = used[lead // 3]
    second = order[np.minimum(first + 1, max(len(order) - 1, 0))]
    f1 = np.where(uses >= 2, used[second // 3], -1)

    n0, n1 = normal[f0], normal[np.maximum(f1, 0)]
    h0 = has_normal[f0]
    h1 = (f1 >= 0) & has_normal[np.maximum(f1, 0)]
    borrow0, borrow1 = ~h0 & h1, ~h1
    n0[borrow0] = n1[borrow0]  # a face without a normal takes the other face's
    n1[borrow1] = n0[borrow1]  # ... and so does a border edge's missing second face
    degenerate = ~h0 & ~h1
    nonmanifold = uses >= 3
    cos = np.einsum("ij,ij->i", n0, n1)
    crease = ((cos < math.cos(math.radians(angle)) - COSINE_MARGIN) & ~degenerate) | nonmanifold
    fm = mesh.face_material
    material = (f1 >= 0) & (fm[f0] != fm[np.maximum(f1, 0)])
    if nonmanifold.any():  # any of the 3+ faces differing from the first counts
        group = np.repeat(np.arange(len(first)), uses)
        extra = np.flatnonzero(nonmanifold[group])
        differs = fm[used[order[extra] // 3]] != fm[f0[group[extra]]]
        material[group[extra[differs]]] = True

    classes = (uses == 1).astype(np.uint8) * np.uint8(EdgeClass.BORDER)
    classes |= crease.astype(np.uint8) * np.uint8(EdgeClass.CREASE)
    classes |= material.astype(np.uint8) * np.uint8(EdgeClass.MATERIAL)
    classes |= nonmanifold.astype(np.uint8) * np.uint8(EdgeClass.NONMANIFOLD)
    classes |= degenerate.astype(np.uint8) * np.uint8(EdgeClass.DEGENERATE)
    edges = np.empty((len(first), 2), dtype=np.int32)
    edges[:, 0], edges[:, 1] = a[lead], b[lead]
    faces = np.empty((len(first), 2), dtype=np.int32)
    faces[:, 0], faces[:, 1] = f0, f1
    normals = np.empty((len(first), 2, 3), dtype=np.float32)
    normals[:, 0], normals[:, 1] = n0, n1
    return EdgeTable(
        edges=_frozen(edges),
        faces=_frozen(faces),
        normals=_frozen(normals),
        classes=_frozen(classes),
        uses=_frozen(uses),
        face_normal=_frozen(normal),
        crease_angle=angle,
    )


def _sort_grouped(key: np.ndarray) -> np.ndarray:
    """argsort of ``key`` with equal keys in index order: an unstable sort (about twice as fast
    as a stable one on millions of keys), then the few groups that came out of order fixed."""
    order = np.argsort(key)
    if len(order) < 2:
        return order
    sk = key[order]
    same = sk[1:] == sk[:-1]
    # Pairs (the manifold case): swap the two entries where they are reversed.
    bad = same & (order[1:] < order[:-1])
    if not bad.any():
        return order
    triple = np.zeros(len(order), dtype=bool)
    triple[1:-1] = same[1:] & same[:-1]  # an entry inside a run of 3+: sort those runs fully
    in_run = triple.copy()
    in_run[:-1] |= triple[1:]
    in_run[1:] |= triple[:-1]
    if in_run.any():
        pos = np.flatnonzero(in_run)
        order[pos] = order[pos][np.lexsort((order[pos], sk[pos]))]
        bad = same & (order[1:] < order[:-1])
    swap = np.flatnonzero(bad)
    order[swap], order[swap + 1] = order[swap + 1], order[swap].copy()
    return order
