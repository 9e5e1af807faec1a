"""EXT_meshopt_compression: a compressed bufferView back as its plain bytes.

The decoder is meshoptimizer's own C++ (release 1.3, the npm package 1.3.0 that the fixtures are
encoded with) through the ``meshopt`` binding from PyPI, imported here only when a file needs it.
The extension's JSON (``bufferViews[i].extensions.EXT_meshopt_compression``) names a slice of a
source buffer, the mode (ATTRIBUTES, TRIANGLES, INDICES), an optional filter (OCTAHEDRAL,
QUATERNION, EXPONENTIAL, COLOR), the element count and stride; the decoded view is
``count * byteStride`` bytes, which must be the view's ``byteLength``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .mesh import MeshError

EXTENSION = "EXT_meshopt_compression"
MODES = ("ATTRIBUTES", "TRIANGLES", "INDICES")
FILTERS = ("NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL", "COLOR")
# What one file's decoded views and accessors (read as float64, in gltf_reader.py) may take in
# all: a guard against a few bytes that claim a huge count (a run of equal values compresses to
# next to nothing; an accessor without a bufferView is all zeros; primitives may share one).
# 2 M triangles, the default triangle limit, as 32-bit indices is 24 MiB; 512 MiB leaves room
# for many attributes.
MAX_DECODED_BYTES = 512 << 20


def available() -> bool:
    """Whether the decoder can be imported (it is a declared dependency; a broken install
    refuses meshopt files by name instead of failing on them)."""
    try:
        import meshopt  # noqa: F401
    except ImportError:
        return False
    return True


def decode_view(ext: dict[str, Any], source: bytes, where: str, limit: int) -> bytes:
    """The plain bytes of a bufferView (``where`` names it in errors) from its compressed
    ``source`` slice, refused before decoding where they would be more than ``limit`` bytes
    (what is left of MAX_DECODED_BYTES for the file)."""
    where = f"{where} ({EXTENSION})"
    try:
        count, stride = int(ext["count"]), int(ext["byteStride"])
        mode, filter_ = str(ext["mode"]), str(ext.get("filter", "NONE"))
    except (KeyError, TypeError, ValueError):
        raise MeshError(f"{where} lacks its count, byteStride or mode") from None
    if mode not in MODES or filter_ not in FILTERS:
        raise MeshError(f"{where}: unknown mode {mode!r} or filter {filter_!r}")
    if count < 0 or stride <= 0 or count * stride > limit:
        raise MeshError(
            f"{where} decodes to {count} x {stride} bytes, more than the {limit} bytes left "
            f"of the {MAX_DECODED_BYTES} a file may decode to"
        )
    import meshopt  # here: only meshopt files need it

    try:
        rows = meshopt.decode_gltf_buffer(
            source, count, stride, mode, None if filter_ == "NONE" else filter_
        )
    except Exception:  # the binding raises ValueError or RuntimeError on bad data
        raise MeshError(f"{where} could not be decoded: its compressed data is damaged") from None
    return np.ascontiguousarray(rows).tobytes()
