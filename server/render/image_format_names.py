"""The image formats by name: suffixes, media types, which targets and options each takes.

What the web process and the command line read to check a request, with nothing heavy
imported (the encoders, with numpy, Pillow and OpenEXR, are in image_formats.py, which the
worker runs; tests/test_web_imports.py checks the web process never loads them).
"""

from __future__ import annotations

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
