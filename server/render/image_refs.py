"""References to user images (X-toon tone maps and the like): their syntax and limits.

A reference is ``file:NAME.png`` (the textures folder, ``TOONLAB_TEXTURES_DIR``) or
``upload:HASH.png`` (the uploads folder). Parameter models check only the syntax
(``check_image_ref``), at validation time, in the web process; whether the file exists, is a
PNG and has a usable size is found where it is read, in the render worker (``images.py``), and
reported as ``ImageError`` naming the parameter (the API answers 422).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Annotated

from pydantic import AfterValidator, WithJsonSchema

# Used with fullmatch: '$' alone also matches before a final newline.
IMAGE_REF_RE = re.compile(
    r"^(file:[A-Za-z0-9_\-][A-Za-z0-9_\-.]{0,123}\.png|upload:[0-9a-f]{16,64}\.png)$"
)
IMAGE_REF_PATTERN = IMAGE_REF_RE.pattern
MAX_IMAGE_SIDE = 1024
MIN_IMAGE_SIDE = 2
MAX_IMAGE_BYTES = 16 * 1024 * 1024  # a 1024² RGBA PNG at worst is ~4 MiB; more is not an image


class ParameterError(ValueError):
    """A parameter whose value is found unusable only when its data is built, in the worker (a
    hatching TAM whose darkest tone its strokes cannot reach); ``loc`` is the parameter's path
    in the preset. Reported as a validation error of the preset (failure kind ``kind``)."""

    kind = "preset"
    error_type = "value_error"

    def __init__(self, message: str, loc: Sequence[str | int] = ()) -> None:
        super().__init__(message)
        self.message = message
        self.loc = tuple(loc)

    def as_errors(self) -> list[dict[str, object]]:
        """The shape of a FastAPI validation error, so clients handle both alike."""
        return [{"loc": ["body", *self.loc], "msg": self.message, "type": self.error_type}]


class ImageError(ParameterError):
    """A user image that cannot be used; ``loc`` is the parameter's path in the preset."""

    kind = "image"
    error_type = "image_error"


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
