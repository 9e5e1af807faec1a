"""PNG encoding of rendered frames.

Pillow's zlib at level 1 (the default, TOONLAB_PNG_COMPRESS_LEVEL) with no optimisation pass:
toon images are large flat areas, so level 1 already compresses them well, and higher levels
cost several times the encode time for a few per cent of size (see bench/README.md).
"""

from __future__ import annotations

import io

import numpy as np
from PIL import Image


def encode_png(pixels: np.ndarray | Image.Image, compress_level: int = 1) -> bytes:
    image = pixels if isinstance(pixels, Image.Image) else Image.fromarray(pixels)
    buf = io.BytesIO()
    image.save(buf, format="PNG", compress_level=compress_level, optimize=False)
    return buf.getvalue()


def decode_png(data: bytes) -> np.ndarray:
    """(H, W, 3) uint8; what tests and the regression command compare."""
    with Image.open(io.BytesIO(data)) as img:
        return np.asarray(img.convert("RGB"))
