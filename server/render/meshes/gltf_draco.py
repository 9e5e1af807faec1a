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
