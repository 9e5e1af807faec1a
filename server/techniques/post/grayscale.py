"""Black & white: colour-space conversion to luma, Y = R·wr + G·wg + B·wb, with the Rec. 601
weights (0.299, 0.587, 0.114) or the Rec. 709 ones (0.2126, 0.7152, 0.0722), applied to the
stored values (luma, not linear luminance). One full-screen pass (shaders/post/grayscale.frag).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from ...schema_types import Float
from ..registry import register
from .common import Addressing, addressing_field, amount_field, per_pixel_effect

LUMA = {"rec601": (0.299, 0.587, 0.114), "rec709": (0.2126, 0.7152, 0.0722)}


class GrayscaleParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    weights: Literal["rec601", "rec709"] = Field(
        "rec601", description="Luma weights: Rec. 601 (NTSC, JPEG) or Rec. 709 (sRGB, HDTV)"
    )
    amount: Float = amount_field()
    addressing: Addressing = addressing_field()


register(
    per_pixel_effect(
        "grayscale",
        title="Black & white (luma)",
        description=__doc__ or "",
        params=GrayscaleParams,
        function="grayscale_effect",
        arguments=(("u_luma", "vec3"), ("u_amount", "float")),
        uniforms=lambda p, scene: {"u_luma": LUMA[p.weights], "u_amount": p.amount},
        fragment="post/grayscale.frag",
    )
)
