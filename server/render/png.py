"""PNG encoding of rendered frames.

Two encoders, chosen by measurement (bench/png_encoders.py; figures in bench/README.md):

- ``encode_frame``, every frame the worker sends (REST, the stream, ``toonlab render -o``,
  regress, sweep cells): the PNG written here, rows unfiltered, deflated by ISA-L (the ``isal``
  package) at its level 1. On the presets' frames it is 20–45× faster than Pillow at level 1
  (0.13 against 4.1 ms for the default preset at 512²) for the same total size (toon frames are
  flat areas, which deflate's matches take whole without a row filter; gradient-heavy frames
  come out up to ~1.35× larger, flat ones up to 0.8×). Pillow does it instead where ``isal``
  does not import, for an array this writer does not take (16-bit, anything but (H, W),
  (H, W, 3) or (H, W, 4) uint8), and for a compression level other than 0 or 1
  (``TOONLAB_PNG_COMPRESS_LEVEL``: above 1 asks for smaller frames at Pillow's cost).
- ``encode_png``, Pillow's zlib(-ng) with no optimisation pass: contact sheets, regress diff
  images, the SVG underlay, and the fallback above.

Both decode to the same pixels (tests/test_png.py).
"""

from __future__ import annotations

import io
import struct
import zlib
from collections.abc import Callable

import numpy as np
from PIL import Image

try:
    from isal import isal_zlib as _isal
except ImportError:  # not installed (or no wheel for this platform): Pillow encodes
    _isal = None

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
# PNG colour types by channel count: greyscale, RGB, RGBA
_COLOUR_TYPES = {1: 0, 3: 2, 4: 6}


def fast_encoder() -> str:
    """The encoder ``encode_frame`` uses at level 0 or 1 on this installation."""
    return "isal" if _isal is not None else "pillow"


def encode_png(pixels: np.ndarray | Image.Image, compress_level: int = 1) -> bytes:
    image = pixels if isinstance(pixels, Image.Image) else Image.fromarray(pixels)
    buf = io.BytesIO()
    image.save(buf, format="PNG", compress_level=compress_level, optimize=False)
    return buf.getvalue()


def encode_frame(pixels: np.ndarray, compress_level: int = 1) -> bytes:
    """A frame as PNG, fast (the module's note says when it is Pillow's instead)."""
    channels = 1 if pixels.ndim == 2 else pixels.shape[-1] if pixels.ndim == 3 else 0
    if (
        _isal is None
        or compress_level not in (0, 1)
        or pixels.dtype != np.uint8
        or channels not in _COLOUR_TYPES
        or pixels.size == 0
    ):
        return encode_png(pixels, compress_level)
    isal = _isal
    return assemble_png(pixels, lambda rows: isal.compress(rows, compress_level))


def assemble_png(pixels: np.ndarray, deflate: Callable[[np.ndarray], bytes]) -> bytes:
    """(H, W), (H, W, 3) or (H, W, 4) uint8 or uint16 as a PNG of 8 or 16 bits a channel: rows
    with filter type None, ``deflate`` making the zlib stream of them (bench/png_encoders.py
    tries other deflaters through it; image_formats.encode_png16 writes 16-bit files with it)."""
    channels = 1 if pixels.ndim == 2 else pixels.shape[2]
    height, width = pixels.shape[:2]
    depth = 16 if pixels.dtype == np.uint16 else 8
    samples = pixels.astype(">u2").view(np.uint8) if depth == 16 else pixels
    row_bytes = width * channels * depth // 8
    rows = np.empty((height, 1 + row_bytes), np.uint8)
    rows[:, 0] = 0  # filter type None on every row
    rows[:, 1:] = samples.reshape(height, row_bytes)
    header = struct.pack(">IIBBBBB", width, height, depth, _COLOUR_TYPES[channels], 0, 0, 0)
    return b"".join(
        (
            PNG_SIGNATURE,
            _chunk(b"IHDR", header),
            _chunk(b"IDAT", deflate(rows)),
            _chunk(b"IEND", b""),
        )
    )


def _chunk(kind: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(data, zlib.crc32(kind))
    return b"".join((struct.pack(">I", len(data)), kind, data, struct.pack(">I", crc)))


def decode_png(data: bytes) -> np.ndarray:
    """(H, W, 3) uint8; what tests and the regression command compare."""
    with Image.open(io.BytesIO(data)) as img:
        return np.asarray(img.convert("RGB"))
