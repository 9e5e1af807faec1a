"""User images, loaded safely where they are read (the render worker): the file a reference
names (``image_refs.py``: the syntax, checked at validation), that it is a PNG of a usable size,
decoded to 8-bit RGB and cached by path, size and modification time.
"""

from __future__ import annotations

import warnings
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from .image_refs import MAX_IMAGE_BYTES, MAX_IMAGE_SIDE, MIN_IMAGE_SIDE, ImageError, check_image_ref

# Decoded images by (path, size, mtime, limit): a tone map is read on every render otherwise.
_CACHE: OrderedDict[tuple[str, int, int, int], np.ndarray] = OrderedDict()
_CACHE_LEN = 8


def load_user_image(
    ref: str,
    folders: Mapping[str, Path | None],
    max_size: int = MAX_IMAGE_SIDE,
    loc: Sequence[str | int] = (),
) -> np.ndarray:
    """(H, W, 3) uint8, top row first, of the PNG that ``ref`` names.

    ``folders`` maps the reference kind ('file', 'upload') to its folder. Raises ImageError
    when the name is malformed, the file is missing, not a PNG, or a side is outside
    MIN_IMAGE_SIDE..max_size.
    """
    try:
        check_image_ref(ref)
    except ValueError as exc:
        raise ImageError(str(exc), loc) from None
    kind, _, name = ref.partition(":")
    folder = folders.get(kind)
    if folder is None:
        raise ImageError(f"no folder is configured for {kind!r} images", loc)
    path = (folder / name).resolve()
    if path.parent != folder.resolve() or not path.is_file():
        raise ImageError(f"image {ref!r} not found in the {kind} folder", loc)
    st = path.stat()
    if st.st_size > MAX_IMAGE_BYTES:
        raise ImageError(f"image {ref!r} is larger than {MAX_IMAGE_BYTES} bytes", loc)
    key = (str(path), st.st_size, st.st_mtime_ns, max_size)
    cached = _CACHE.get(key)
    if cached is not None:
        _CACHE.move_to_end(key)
        return cached
    pixels = _decode(path, ref, max_size, loc)
    _CACHE[key] = pixels
    while len(_CACHE) > _CACHE_LEN:
        _CACHE.popitem(last=False)
    return pixels


def _decode(path: Path, ref: str, max_size: int, loc: Sequence[str | int]) -> np.ndarray:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            # formats=: only the PNG decoder is tried, whatever the bytes claim to be.
            with Image.open(path, formats=["PNG"]) as img:
                w, h = img.size  # from the header, before any pixel is decoded
                if not (MIN_IMAGE_SIDE <= w <= max_size and MIN_IMAGE_SIDE <= h <= max_size):
                    raise ImageError(
                        f"image {ref!r} is {w}×{h}; each side must be within "
                        f"{MIN_IMAGE_SIDE}..{max_size} pixels",
                        loc,
                    )
                pixels = _to_rgb8(img)
    except ImageError:
        raise
    except Exception as exc:  # Pillow raises many kinds on malformed input
        # Pillow names the file by its absolute path; the user knows it by the reference.
        reason = str(exc).replace(str(path), ref.partition(":")[2])
        raise ImageError(f"image {ref!r} is not a readable PNG: {reason}", loc) from None
    out = np.ascontiguousarray(pixels)
    out.setflags(write=False)  # shared through the cache
    return out


def _to_rgb8(img: Image.Image) -> np.ndarray:
    """Palette, grey, grey+alpha, RGBA and 16-bit PNGs to 8-bit RGB (alpha is dropped)."""
    if img.mode.startswith("I"):  # 16-bit grey: Pillow's convert would clip, not scale
        grey = np.asarray(img, dtype=np.float64) / 65535.0
        grey8 = np.clip(np.round(grey * 255.0), 0, 255).astype(np.uint8)
        return np.repeat(grey8[:, :, None], 3, axis=2)
    return np.asarray(img.convert("RGB"), dtype=np.uint8)
