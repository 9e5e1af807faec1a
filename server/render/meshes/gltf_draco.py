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
# steps by default, so the two copies lie up to a step apart. Border points of two different
# Draco primitives closer than this (a 1/4096 of the larger primitive, 4 steps at 14 bits) are
# one point.
SEAM_FRACTION = 1.0 / 4096


def close_seams(positions: list[np.ndarray], faces: list[np.ndarray], draco: list[bool]) -> int:
    """Snap the border points of Draco primitives onto each other where two primitives' copies of
    a seam point lie within the quantization's reach (SEAM_FRACTION), so that welding makes the
    seam one edge again. ``positions`` are changed in place; returns how many points moved.

    Only points on a primitive's border (an edge of one triangle) of a Draco primitive are
    candidates, and only groups holding points of two primitives or more are merged."""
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
    rep = np.arange(len(p))
    # Points within ``reach`` (in each axis) share a cell of side 2 x reach in at least one of
    # the eight grids shifted by 0 or ``reach`` along each axis. A cell holding points of two
    # primitives or more joins them all to its smallest representative, until nothing changes.
    shifts = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)]) * reach
    groups = []
    for shift in shifts:
        keys = np.floor((p + shift) / (2 * reach)).astype(np.int64)
        group = np.unique(keys, axis=0, return_inverse=True)[1].reshape(-1)
        lo = np.full(group.max() + 1, o.max())
        hi = np.full(group.max() + 1, o.min())
        np.minimum.at(lo, group, o)
        np.maximum.at(hi, group, o)
        take = (lo != hi)[group]
        groups.append((group[take], np.flatnonzero(take)))
    for _ in range(len(p)):
        before = rep.copy()
        for group, members in groups:
            smallest = np.full(len(p), len(p))
            np.minimum.at(smallest, group, rep[members])
            rep[members] = np.minimum(rep[members], smallest[group])
        rep = rep[rep]
        if np.array_equal(rep, before):
            break
    moved = np.flatnonzero(rep != np.arange(len(p)))
    starts = np.cumsum([0] + [len(w) for w in where[:-1]])
    for k, (i, w) in enumerate(zip((int(x[0]) for x in owner), where, strict=True)):
        span = slice(starts[k], starts[k] + len(w))
        positions[i][w] = p[rep[span]]
    return int(len(moved))
