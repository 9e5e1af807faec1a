"""Contrast enhancement: a linear curve about a pivot per channel,
c' = clamp((c - pivot)·contrast + pivot + brightness, 0, ceiling), the ceiling 1 on an 8-bit
frame and none on an HDR one (values over 1 survive to the tone mapper). One full-screen pass
(shaders/post/contrast.frag)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ...schema_types import Float
from ..registry import register
from .common import Addressing, addressing_field, ceiling, per_pixel_effect


class ContrastParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    contrast: Float = Field(
        1.5, ge=0.0, le=10.0, description="Slope of the curve: > 1 enhances, < 1 flattens"
    )
    pivot: Float = Field(0.5, ge=0.0, le=1.0, description="The value the curve turns about")
    brightness: Float = Field(0.0, ge=-1.0, le=1.0, description="Added after the curve")
    addressing: Addressing = addressing_field()


register(
    per_pixel_effect(
        "contrast",
        title="Contrast enhancement",
        description=__doc__ or "",
        params=ContrastParams,
        function="contrast_effect",
        arguments=(
            ("u_contrast", "float"),
            ("u_pivot", "float"),
            ("u_brightness", "float"),
            ("u_ceiling", "float"),
        ),
        uniforms=lambda p, scene: {
            "u_contrast": p.contrast,
            "u_pivot": p.pivot,
            "u_brightness": p.brightness,
            "u_ceiling": ceiling(scene),
        },
        fragment="post/contrast.frag",
    )
)
