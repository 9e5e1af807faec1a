"""Contrast enhancement: a linear curve about a pivot per channel,
c' = clamp((c - pivot)·contrast + pivot + brightness, 0, ceiling), the ceiling 1 on an 8-bit
frame and none on an HDR one (values over 1 survive to the tone mapper). One full-screen pass
(shaders/post/contrast.frag)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ..render.fusion import PixelEffect
from ..render.plan import SceneInfo, ScreenPass
from ..schema_types import Float
from . import register
from .base import Technique
from .post_common import (
    SCREEN_QUAD,
    SOURCE_LIB,
    Addressing,
    addressing_field,
    ceiling,
    image_pass,
)

LIBRARY = "post/contrast.glsl"
FRAGMENT = "post/contrast.frag"


class ContrastParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    contrast: Float = Field(
        1.5, ge=0.0, le=10.0, description="Slope of the curve: > 1 enhances, < 1 flattens"
    )
    pivot: Float = Field(0.5, ge=0.0, le=1.0, description="The value the curve turns about")
    brightness: Float = Field(0.0, ge=-1.0, le=1.0, description="Added after the curve")
    addressing: Addressing = addressing_field()


def build(params: ContrastParams, scene: SceneInfo) -> list[ScreenPass]:
    uniforms = {
        "u_contrast": params.contrast,
        "u_pivot": params.pivot,
        "u_brightness": params.brightness,
        "u_ceiling": ceiling(scene),
    }
    return [image_pass("contrast", FRAGMENT, params.addressing, uniforms=uniforms)]


register(
    Technique(
        name="contrast",
        kind="post",
        title="Contrast enhancement",
        description=__doc__ or "",
        params=ContrastParams,
        build=build,
        shader_files=(SCREEN_QUAD, FRAGMENT, LIBRARY, SOURCE_LIB),
        pixel_effect=PixelEffect(
            LIBRARY,
            "contrast_effect",
            (
                ("u_contrast", "float"),
                ("u_pivot", "float"),
                ("u_brightness", "float"),
                ("u_ceiling", "float"),
            ),
        ),
        targets=("contrast",),
    )
)
