"""Field types shared by the preset model and the technique parameter models."""

from __future__ import annotations

import math
import re
from typing import Annotated, Any

from pydantic import AfterValidator, BeforeValidator, WithJsonSchema

HEX_RE = re.compile(r"^#[0-9a-fA-F]{6}$")


def _to_hex(value: Any) -> Any:
    """Accept '#rrggbb' or [r, g, b] in 0..1 and normalise to lower-case '#rrggbb'."""
    if isinstance(value, list | tuple):
        if len(value) != 3 or not all(isinstance(c, int | float) for c in value):
            raise ValueError("a colour list must be [r, g, b] with numbers in 0..1")
        if not all(0.0 <= float(c) <= 1.0 for c in value):
            raise ValueError("colour components must be in 0..1")
        return "#" + "".join(f"{round(float(c) * 255):02x}" for c in value)
    if isinstance(value, str) and HEX_RE.match(value):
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


Vec3 = Annotated[tuple[float, float, float], AfterValidator(_finite)]


def _nonzero(v: tuple[float, float, float]) -> tuple[float, float, float]:
    if math.fsum(c * c for c in v) < 1e-12:
        raise ValueError("a direction must not be the zero vector")
    return v


Direction = Annotated[Vec3, AfterValidator(_nonzero)]
