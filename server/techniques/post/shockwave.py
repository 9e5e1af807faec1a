"""2D shockwave (the post-processing tutorial the lecture cites, geeks3d 2009): a ring of
refraction expanding from a centre. For d = |uv − c| and the ring's radius t, within the ring
(|d − t| ≤ w) the sample moves along uv − c by (d − t)·(1 − |a·(d − t)|^b); elsewhere it stays.
The radius grows with ``u_time``, t = speed·(time − start), repeating every ``period``
seconds when that is not 0; before ``start`` there is no ring. One full-screen pass
(shaders/post/shockwave.frag), usable full-screen and as a stencil area's effect.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, field_validator

from ...render.plan import SceneInfo, ScreenPass
from ...schema_types import Float
from ..base import Technique
from ..registry import register
from .common import SCREEN_QUAD, SOURCE_LIB, Addressing, addressing_field, image_pass

FRAGMENT = "post/shockwave.frag"


class ShockwaveParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    center: tuple[Float, Float] = Field(
        (0.5, 0.5), description="Centre x, y in image coordinates 0..1, origin top-left"
    )
    scale: Float = Field(10.0, gt=0.0, le=100.0, description="a: the ring profile's scale")
    exponent: Float = Field(0.8, gt=0.0, le=10.0, description="b: the ring profile's exponent")
    width: Float = Field(0.1, gt=0.0, le=1.0, description="w: the ring's half width (uv units)")
    speed: Float = Field(
        0.5, ge=0.0, le=10.0, description="How fast the radius grows, uv units per second"
    )
    start: Float = Field(
        0.0,
        ge=-1e6,
        le=1e6,
        description="When the ring starts, in seconds (negative: under way at time 0)",
    )
    period: Float = Field(
        2.0, ge=0.0, le=1e6, description="Seconds after which it starts again (0: once)"
    )
    round: bool = Field(
        False,
        description="Measure distance in image heights so the ring is a circle on a "
        "non-square image (the tutorial measures in uv, an ellipse there)",
    )
    addressing: Addressing = addressing_field()

    @field_validator("center")
    @classmethod
    def _center(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not all(0.0 <= c <= 1.0 for c in v):
            raise ValueError("center x and y are within 0..1")
        return v


def build(params: ShockwaveParams, scene: SceneInfo) -> list[ScreenPass]:
    cx, cy = params.center
    uniforms = {
        "u_center": (cx, 1.0 - cy),
        "u_shape": (params.scale, params.exponent, params.width),
        "u_speed": params.speed,
        "u_start": params.start,
        "u_period": params.period,
        "u_round": params.round,
    }
    return [image_pass("shockwave", FRAGMENT, params.addressing, uniforms=uniforms)]


register(
    Technique(
        name="shockwave",
        kind="post",
        title="Shockwave (an expanding ring of refraction)",
        description=__doc__ or "",
        params=ShockwaveParams,
        build=build,
        shader_files=(SCREEN_QUAD, FRAGMENT, SOURCE_LIB),
        targets=("shockwave",),
    )
)
