"""Black & white: colour-space conversion to luma, Y = R·wr + G·wg + B·wb, with the Rec. 601
weights (0.299, 0.587, 0.114) or the Rec. 709 ones (0.2126, 0.7152, 0.0722), applied to the
stored values (luma, not linear luminance). One full-screen pass (shaders/post/grayscale.frag).
"""

from __future__ import annotations

from typing import Literal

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
    amount_field,
    image_pass,
)

LIBRARY = "post/grayscale.glsl"
FRAGMENT = "post/grayscale.frag"
LUMA = {"rec601": (0.299, 0.587, 0.114), "rec709": (0.2126, 0.7152, 0.0722)}


class GrayscaleParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    weights: Literal["rec601", "rec709"] = Field(
        "rec601", description="Luma weights: Rec. 601 (NTSC, JPEG) or Rec. 709 (sRGB, HDTV)"
    )
    amount: Float = amount_field()
    addressing: Addressing = addressing_field()


def build(params: GrayscaleParams, scene: SceneInfo) -> list[ScreenPass]:
    uniforms = {"u_luma": LUMA[params.weights], "u_amount": params.amount}
    return [image_pass("grayscale", FRAGMENT, params.addressing, uniforms=uniforms)]


register(
    Technique(
        name="grayscale",
        kind="post",
        title="Black & white (luma)",
        description=__doc__ or "",
        params=GrayscaleParams,
        build=build,
        shader_files=(SCREEN_QUAD, FRAGMENT, LIBRARY, SOURCE_LIB),
        pixel_effect=PixelEffect(
            LIBRARY, "grayscale_effect", (("u_luma", "vec3"), ("u_amount", "float"))
        ),
        targets=("grayscale",),
    )
)
