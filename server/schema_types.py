"""Field types shared by the preset model and the technique parameter models."""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Callable
from typing import Annotated, Any

from pydantic import AfterValidator, BeforeValidator, WithJsonSchema
from pydantic_core import PydanticCustomError

# Patterns here and in the other modules are used with fullmatch: Python's '$' also matches
# before a final newline. The anchors stay for the JSON Schema, where they mean what they say.
HEX_RE = re.compile(r"^#[0-9a-fA-F]{6}$")

JSON_KINDS = {
    bool: "a boolean",
    str: "a string",
    type(None): "null",
    list: "an array",
    dict: "an object",
}


# Exactly these types (not bool, a subclass of int) are real numbers: checked first, by identity.
_PLAIN_NUMBERS = frozenset((int, float))


def _json_number_of(what: str, error: str) -> Callable[[Any], Any]:
    """A before-validator letting only JSON numbers through: pydantic's lax mode would take
    true as 1 and "2" as 2."""

    def check(value: Any) -> Any:
        if type(value) in _PLAIN_NUMBERS:  # what JSON gives; the ABC check below is slow
            return value
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            kind = JSON_KINDS.get(type(value), f"a {type(value).__name__}")
            raise PydanticCustomError(
                error, f"Input should be {what}, not {{kind}}", {"kind": kind}
            )
        return value

    return check


json_number = _json_number_of("a number", "number_type")
json_integer = _json_number_of("an integer", "int_type")


def is_finite_number(value: Any) -> bool:
    """A JSON number that fits a float and is finite (a 400-digit integer does not fit)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


Float = Annotated[float, BeforeValidator(json_number)]
"""A JSON number (an integer is fine); never a boolean or a numeric string."""

Int = Annotated[int, BeforeValidator(json_integer)]
"""A JSON integer (2.0 is fine, 2.5 is not); never a boolean or a numeric string."""


def _to_hex(value: Any) -> Any:
    """Accept '#rrggbb' or [r, g, b] in 0..1 and normalise to lower-case '#rrggbb'."""
    if isinstance(value, list | tuple):
        if len(value) != 3 or not all(map(is_finite_number, value)):
            raise ValueError("a colour list must be [r, g, b] with numbers in 0..1")
        if not all(0.0 <= float(c) <= 1.0 for c in value):
            raise ValueError("colour components must be in 0..1")
        return "#" + "".join(f"{round(float(c) * 255):02x}" for c in value)
    if isinstance(value, str) and HEX_RE.fullmatch(value):
        return value.lower()
    raise ValueError("a colour is '#rrggbb' or [r, g, b] with components in 0..1")


Color = Annotated[
    str,
    BeforeValidator(_to_hex),
    WithJsonSchema({"type": "string", "format": "color", "pattern": HEX_RE.pattern}),
]


def rgb(color: str) -> tuple[float, float, float]:
    """'#rrggbb' to floats in 0..1, as the shaders take them (no colour management)."""
    return tuple(int(color[i : i + 2], 16) / 255.0 for i in (1, 3, 5))  # type: ignore[return-value]


def _finite(v: tuple[float, float, float]) -> tuple[float, float, float]:
    if not all(math.isfinite(c) for c in v):
        raise ValueError("components must be finite numbers")
    return v


Vec3 = Annotated[tuple[Float, Float, Float], AfterValidator(_finite)]


def _nonzero(v: tuple[float, float, float]) -> tuple[float, float, float]:
    if math.fsum(c * c for c in v) < 1e-12:
        raise ValueError("a direction must not be the zero vector")
    return v


Direction = Annotated[Vec3, AfterValidator(_nonzero)]
