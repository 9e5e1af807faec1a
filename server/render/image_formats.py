"""Image files besides the 8-bit PNG (server/render/png.py): JPEG, WebP and TIFF of the 8-bit
frame (Pillow), OpenEXR of a target's stored values (the ASWF's ``OpenEXR`` bindings), and
16-bit PNG of the G-buffer's normal or depth.

No GL here: the worker reads the pixels (``Renderer.read_float``, what ``json-probe`` reads)
and hands them over; the command line and the API name the formats through ``SUFFIXES`` and
``FORMATS``.
"""

from __future__ import annotations

import io
import zlib
from collections.abc import Mapping

import numpy as np
from PIL import Image

from .png import assemble_png

# A file suffix and the format it writes (``toonlab render -o``): the suffix is the format.
SUFFIXES = {
    ".png": "png",
    ".jpg": "jpeg",
    ".jpeg": "jpeg",
    ".webp": "webp",
    ".tif": "tiff",
    ".tiff": "tiff",
    ".exr": "exr",
}
# The formats the worker's "image" job writes (png, the 8-bit PNG, is its "render" job), and
# the media type of each.
FORMATS = {
    "jpeg": "image/jpeg",
    "webp": "image/webp",
    "tiff": "image/tiff",
    "exr": "image/x-exr",
    "png16": "image/png",
}
# Written from the 8-bit frame; the others from the target's stored values.
EIGHT_BIT_FORMATS = ("jpeg", "webp", "tiff")
# The formats that take a quality (1..100); WebP without one is lossless.
QUALITY_FORMATS = ("jpeg", "webp")
MIN_QUALITY, MAX_QUALITY = 1, 100
DEFAULT_JPEG_QUALITY = 90
# 16-bit PNG holds the G-buffer's views: the normal (RGB) and the depth (grey).
PNG16_TARGETS = ("normal", "depth")


def encode_8bit(pixels: np.ndarray, fmt: str, quality: int | None = None) -> bytes:
    """(H, W, 3) uint8 as JPEG (``quality``, default 90), WebP (lossless unless ``quality``)
    or TIFF (deflate: lossless)."""
    image = Image.fromarray(pixels)
    buf = io.BytesIO()
    if fmt == "jpeg":
        image.save(buf, format="JPEG", quality=quality or DEFAULT_JPEG_QUALITY)
    elif fmt == "webp":
        if quality is None:
            image.save(buf, format="WEBP", lossless=True)
        else:
            image.save(buf, format="WEBP", quality=quality)
    elif fmt == "tiff":
        image.save(buf, format="TIFF", compression="tiff_adobe_deflate")
    else:
        raise ValueError(f"not an 8-bit format: {fmt!r}")
    return buf.getvalue()


def to_uint16(values: np.ndarray) -> np.ndarray:
    """Values in 0..1 as 16-bit steps (round(v * 65535)); outside 0..1 clamped, NaN as 0."""
    clean = np.nan_to_num(np.asarray(values, dtype=np.float64), nan=0.0)
    return np.round(np.clip(clean, 0.0, 1.0) * 65535.0).astype(np.uint16)


def encode_png16(values: np.ndarray, compress_level: int = 6) -> bytes:
    """(H, W) or (H, W, 3) uint16 as a 16-bit greyscale or RGB PNG (Pillow writes 16 bits only
    for grey, so the file is put together here: IHDR, one zlib IDAT of filter-0 rows, IEND)."""
    if values.dtype != np.uint16 or values.ndim not in (2, 3):
        raise ValueError("a 16-bit PNG is made from (H, W) or (H, W, 3) uint16")
    if values.ndim == 3 and values.shape[2] != 3:
        raise ValueError("a 16-bit PNG is made from (H, W) or (H, W, 3) uint16")
    return assemble_png(values, lambda rows: zlib.compress(rows.tobytes(), compress_level))


def encode_exr(rgba: np.ndarray, attributes: Mapping[str, str]) -> bytes:
    """(H, W, 4) float16 or float32, top row first, as a single-part scanline OpenEXR file
    (ZIP compressed: lossless) with channels R, G, B, A of that type, the values as they are
    (above 1, below 0, Inf, NaN), and ``attributes`` as string attributes of its header."""
    import OpenEXR  # here: the worker's fork server imports this module, never its threads

    if rgba.ndim != 3 or rgba.shape[2] != 4 or rgba.dtype not in (np.float16, np.float32):
        raise ValueError("an EXR is made from (H, W, 4) float16 or float32")
    header: dict[str, object] = {
        "compression": OpenEXR.ZIP_COMPRESSION,
        "type": OpenEXR.scanlineimage,
        **{str(k): str(v) for k, v in attributes.items()},
    }
    exr = OpenEXR.File(header, {"RGBA": np.ascontiguousarray(rgba)}, 1)
    buf = io.BytesIO()
    exr.write(buf)
    return buf.getvalue()
