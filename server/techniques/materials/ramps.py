"""1D colour ramps shared by the TF2 and Gooch techniques: user gradient stops and the built-in
TF2 diffuse warp ramps, sampled into (1, W, 3) textures with ``ramp_texture``.

Two ways to sample a ramp function f on [0, 1] into W texels, matching how the shaders look
them up (see ``ramp_texel_positions``):

- linear filtering: texel i holds f(i / (W - 1)) and the shader maps x to
  u = (x (W - 1) + 0.5) / W, so x = 0 and x = 1 land on the first and last texel centres and
  the filtered value is the piecewise-linear interpolation of the samples (exact ends);
- nearest filtering: texel i covers the slice [i / W, (i + 1) / W) and holds f at the slice
  centre, (i + 0.5) / W; the shader looks up u = x (GL's ordinary mapping).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from ...render.plan import Filter, TextureSpec, ramp_texture
from ...schema_types import Color, Float, rgb

if TYPE_CHECKING:  # imported where data is built, in the worker (techniques/__init__.py)
    import numpy as np


class GradientStop(BaseModel):
    """One colour stop of a user gradient."""

    model_config = ConfigDict(extra="forbid")

    position: Float = Field(..., ge=0.0, le=1.0, description="Where on the ramp, 0..1")
    color: Color = Field(..., description="Colour at this position")


def _ordered(stops: list[GradientStop]) -> list[GradientStop]:
    positions = [s.position for s in stops]
    if any(b < a for a, b in zip(positions, positions[1:], strict=False)):
        raise ValueError("gradient stop positions must be in non-decreasing order")
    return stops


GradientStops = Annotated[
    list[GradientStop],
    Field(
        min_length=2,
        max_length=16,
        description="2-16 stops in non-decreasing position; colours are interpolated linearly "
        "between stops and held beyond the first and last; two stops at the same position make "
        "a hard step",
    ),
    AfterValidator(_ordered),
]


def stops_from_pairs(pairs: list[tuple[float, str]]) -> list[GradientStop]:
    return [GradientStop(position=p, color=c) for p, c in pairs]


def evaluate_stops(stops: list[GradientStop], x: np.ndarray) -> np.ndarray:
    """Colours (N, 3) in 0..1 of a stop gradient at positions x (N,).

    Piecewise linear; at a repeated position the later stop wins from that position on.
    """
    import numpy as np

    pos = np.array([s.position for s in stops], dtype=np.float64)
    col = np.array([rgb(s.color) for s in stops], dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    i = np.searchsorted(pos, x, side="right")  # pos[i-1] <= x < pos[i]
    lo = np.clip(i - 1, 0, len(pos) - 1)
    hi = np.clip(i, 0, len(pos) - 1)
    span = pos[hi] - pos[lo]
    f = np.where(span > 0, (x - pos[lo]) / np.where(span > 0, span, 1.0), 0.0)
    return col[lo] + (col[hi] - col[lo]) * f[:, None]


def ramp_texel_positions(width: int, filter: Filter) -> np.ndarray:
    """The x each texel of a ramp stands for (see the module docstring)."""
    import numpy as np

    if filter == "linear":
        return np.arange(width) / (width - 1)
    return (np.arange(width) + 0.5) / width


def stops_texture(stops: list[GradientStop], width: int, filter: Filter) -> TextureSpec:
    return ramp_texture(evaluate_stops(stops, ramp_texel_positions(width, filter)), filter=filter)


# Built-in TF2 diffuse warp ramps w(x), x = (α n·l + β)^γ in 0..1. The TF2 paper's ramps are
# painted by artists; these are stand-ins with the same intent: dark but never black shadows and
# a warm, slightly saturated terminator (the "tf2_warm" default), and plain references.
WarpName = Literal["tf2_warm", "tf2_cool", "linear", "two_band", "three_band"]
WARP_RAMPS: dict[str, list[GradientStop]] = {
    # Shadows a dark warm brown, a reddish terminator around x = 0.5, full light at the top.
    "tf2_warm": stops_from_pairs(
        [(0.0, "#2e2424"), (0.35, "#5a3a35"), (0.5, "#a0665a"), (0.68, "#dcb49c"), (1.0, "#ffffff")]
    ),
    # The same shape with blue-violet shadows (a "cool team" variant).
    "tf2_cool": stops_from_pairs(
        [(0.0, "#23263a"), (0.35, "#3b3f62"), (0.5, "#6a6f9a"), (0.68, "#b4b8d4"), (1.0, "#ffffff")]
    ),
    # w(x) = x in grey: shows the bare (α n·l + β)^γ term.
    "linear": stops_from_pairs([(0.0, "#000000"), (1.0, "#ffffff")]),
    # Toon-style hard steps.
    "two_band": stops_from_pairs(
        [(0.0, "#4d4d4d"), (0.5, "#4d4d4d"), (0.5, "#ffffff"), (1.0, "#ffffff")]
    ),
    "three_band": stops_from_pairs(
        [
            (0.0, "#333333"),
            (0.4, "#333333"),
            (0.4, "#8c8c8c"),
            (0.7, "#8c8c8c"),
            (0.7, "#ffffff"),
            (1.0, "#ffffff"),
        ]
    ),
}
