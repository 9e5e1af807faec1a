"""KHR_draco_mesh_compression: a primitive's compressed triangles and attributes.

Decoded by Google's Draco through DracoPy (PyPI), imported here only when a file needs it. The
extension (``primitive.extensions.KHR_draco_mesh_compression``) names the bufferView holding the
Draco stream and, for each glTF attribute, the Draco attribute's unique id; the decoded values
are already dequantized (floats where the accessor says FLOAT). The primitive's own accessors
keep only their count and type: their data is in the stream.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .mesh import MeshError

EXTENSION = "KHR_draco_mesh_compression"


def available() -> bool:
    """Whether DracoPy can be imported (declared; a broken install refuses Draco by name)."""
    try:
        import DracoPy  # noqa: F401
    except ImportError:
        return False
    return True


def decode_primitive(
    ext: dict[str, Any], stream: bytes, names: tuple[str, ...], where: str
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The triangles (F, 3) and the attributes ``names`` (each (N, k) float64) of one primitive."""
    import DracoPy  # here: only Draco files need it

    ids = ext.get("attributes")
    if not isinstance(ids, dict) or not isinstance(ids.get("POSITION"), int):
        raise MeshError(f"{where} ({EXTENSION}) names no POSITION attribute")
    try:
        decoded = DracoPy.decode(stream)
    except Exception:  # DracoPy raises its own kinds on a broken stream
        raise MeshError(f"{where}: its Draco data could not be decoded") from None
    faces = np.asarray(getattr(decoded, "faces", np.empty((0, 3))), dtype=np.int64)
    if faces.size == 0:
        raise MeshError(f"{where}: its Draco data holds a point cloud, not triangles")
    attributes: dict[str, np.ndarray] = {}
    for name in names:
        uid = ids.get(name)
        if not isinstance(uid, int):
            continue
        found = decoded.get_attribute_by_unique_id(uid)
        if found is None:
            raise MeshError(f"{where}: its Draco data has no attribute {uid} ({name})")
        values = np.asarray(found["data"], dtype=np.float64)
        attributes[name] = values.reshape(len(values), -1)
    return faces.reshape(-1, 3), attributes


# How far apart two primitives' copies of one seam point may be stored: Draco quantizes each
# primitive on a grid over its own bounds (glTF Transform's default), 2**14 - 1
# steps by default, so the two copies lie up to a step apart. A border point of a Draco
# primitive closer than this (a 1/4096 of the larger primitive, 4 steps at 14 bits), in each
# axis, to a border point of an earlier Draco primitive is a copy of it.
SEAM_FRACTION = 1.0 / 4096
# Cells of the reach's size holding more border points than this are not a seam's copies (a
# seam point has one copy a primitive meeting there): left as stored, which also bounds the work.
CELL_LIMIT = 8
# Cell coordinates in 21 bits an axis, so that a cell is one int64; a scene spread wider than
# 2**21 reaches has its seams left as stored.
CELL_BITS = 21


def close_seams(positions: list[np.ndarray], faces: list[np.ndarray], draco: list[bool]) -> int:
    """Move each border point (on an edge of one triangle) of a Draco primitive onto its copy in
    an earlier Draco primitive: the nearest border point there within the quantization's reach
    (SEAM_FRACTION) in each axis, so that welding makes the seam one edge again. Point to
    point, never along a chain: a seam denser than the reach keeps its points. ``positions``
    are changed in place; returns how many points moved."""
    chosen = [i for i, d in enumerate(draco) if d and len(faces[i])]
    if len(chosen) < 2:
        return 0
    points, owner, where = [], [], []
    reach = 0.0
    for i in chosen:
        pos, tri = positions[i], faces[i]
        edges = np.sort(tri[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
        unique, counts = np.unique(edges, axis=0, return_counts=True)
        border = np.unique(unique[counts == 1])
        if not len(border):
            continue
        reach = max(reach, float(np.ptp(pos, axis=0).max()) * SEAM_FRACTION)
        points.append(pos[border])
        owner.append(np.full(len(border), i))
        where.append(border)
    if len(points) < 2 or reach <= 0.0:
        return 0
    p, o = np.concatenate(points), np.concatenate(owner)
    cells = np.floor((p - p.min(axis=0)) / reach)
    if cells.max() >= (1 << CELL_BITS) - 1:
        return 0
    cell = cells.astype(np.int64) + 1  # from 1, so that a neighbour's coordinate is not -1
    key = (cell[:, 0] << (2 * CELL_BITS)) | (cell[:, 1] << CELL_BITS) | cell[:, 2]
    order = np.argsort(key, kind="stable")
    sorted_keys = key[order]
    best = np.arange(len(p))  # each point's copy in an earlier primitive (itself: none)
    best_distance = np.full(len(p), np.inf)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                near = key + ((dx << (2 * CELL_BITS)) + (dy << CELL_BITS) + dz)
                lo = np.searchsorted(sorted_keys, near, "left")
                hi = np.searchsorted(sorted_keys, near, "right")
                held = hi - lo
                for k in range(min(int(held.max()), CELL_LIMIT)):
                    query = np.flatnonzero((held > k) & (held <= CELL_LIMIT))
                    other = order[lo[query] + k]
                    gap = np.abs(p[other] - p[query])
                    distance = np.sqrt((gap * gap).sum(axis=1))
                    better = (
                        (o[other] < o[query])
                        & (gap.max(axis=1) <= reach)
                        & (distance < best_distance[query])
                    )
                    best[query[better]] = other[better]
                    best_distance[query[better]] = distance[better]
    # A copy's copy (three primitives meeting at a point): each step is to an earlier
    # primitive, so this ends within as many steps as there are primitives, halved each time.
    while not np.array_equal(best, best[best]):
        best = best[best]
    moved = np.flatnonzero(best != np.arange(len(p)))
    starts = np.cumsum([0] + [len(w) for w in where[:-1]])
    for k, (i, w) in enumerate(zip((int(x[0]) for x in owner), where, strict=True)):
        span = slice(starts[k], starts[k] + len(w))
        positions[i][w] = p[best[span]]
    return int(len(moved))
