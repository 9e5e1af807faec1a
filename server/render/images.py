"""User images (X-toon tone maps and the like): named references, checked and loaded safely.

A reference is ``file:NAME.png`` (the textures folder, ``TOONLAB_TEXTURES_DIR``) or
``upload:HASH.png`` (the uploads folder). Parameter models check only the syntax
(``check_image_ref``), at validation time; whether the file exists, is a PNG and has a usable
size is found where it is read, in the render worker, and reported as ``ImageError`` naming the
parameter (the API answers 422).
"""

from __future__ import annotations

import re
import warnings
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated

import numpy as np
from PIL import Image
from pydantic import AfterValidator, WithJsonSchema

# Used with fullmatch: '$' alone also matches before a final newline.
IMAGE_REF_RE = re.compile(
    r"^(file:[A-Za-z0-9_\-][A-Za-z0-9_\-.]{0,123}\.png|upload:[0-9a-f]{16,64}\.png)$"
)
IMAGE_REF_PATTERN = IMAGE_REF_RE.pattern
MAX_IMAGE_SIDE = 1024
MIN_IMAGE_SIDE = 2
MAX_IMAGE_BYTES = 16 * 1024 * 1024  # a 1024² RGBA PNG at worst is ~4 MiB; more is not an image


class ImageError(ValueError):
    """A user image that cannot be used; ``loc`` is the parameter's path in the preset."""

    def __init__(self, message: str, loc: Sequence[str | int] = ()) -> None:
        super().__init__(message)
        self.message = message
        self.loc = tuple(loc)

    def as_errors(self) -> list[dict[str, object]]:
        """The shape of a FastAPI validation error, so clients handle both alike."""
        return [{"loc": ["body", *self.loc], "msg": self.message, "type": "image_error"}]


def check_image_ref(value: str) -> str:
    """Syntax only: no separators, no '..', a .png name; existence is checked when read."""
    if not isinstance(value, str) or not IMAGE_REF_RE.fullmatch(value) or ".." in value:
        raise ValueError(
            "an image is 'file:NAME.png' from the textures folder or 'upload:HASH.png' "
            "(letters, digits, '_', '-', '.'; no folders)"
        )
    return value


ImageRef = Annotated[
    str,
    AfterValidator(check_image_ref),
    WithJsonSchema({"type": "string", "pattern": IMAGE_REF_PATTERN, "format": "image-ref"}),
]
"""A parameter that names a user image (syntax checked at validation, the file when read)."""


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
