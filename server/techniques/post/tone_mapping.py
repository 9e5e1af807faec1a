"""Tone mapping: an HDR image (the preset's ``hdr`` float scene target, values above 1) to the
displayable 0..1, after an exposure x = c · 2^exposure (stops). Operators, named:

- ``reinhard``: Reinhard et al. 2002, the global operator with a white point, on luminance:
  L = 0.2126 R + 0.7152 G + 0.0722 B (Rec. 709), L_d = L · (1 + L / L_white²) / (1 + L), and
  the colour scaled by L_d / L (hue kept); L_white (``white``) is the smallest luminance
  mapped to 1 (large: the plain L / (1 + L)).
- ``aces``: the ACES filmic curve as fitted by Narkowicz (2015), per channel,
  f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14); his fit expects x pre-scaled by 0.6
  for the reference exposure: exposure −0.737 stops does that.
- ``clamp``: min(x, 1), what an 8-bit target does (the comparison).

Results are clamped to 0..1. The operators apply to the stored values: the pipeline keeps no
separate linear space (as for black & white). One pass (shaders/post/tone_mapping.frag).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from ...schema_types import Float
from ..registry import register
from .common import Addressing, addressing_field, per_pixel_effect

OPERATORS = {"clamp": 0, "reinhard": 1, "aces": 2}
LUMINANCE = (0.2126, 0.7152, 0.0722)


class ToneMappingParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    operator: Literal["reinhard", "aces", "clamp"] = Field(
        "aces", description="reinhard (2002, luminance, white point), aces (Narkowicz's fit), clamp"
    )
    exposure: Float = Field(0.0, ge=-16.0, le=16.0, description="Stops: x = c · 2^exposure")
    white: Float = Field(
        4.0, gt=0.0, le=1.0e4, description="reinhard: L_white, the luminance mapped to 1"
    )
    addressing: Addressing = addressing_field()


register(
    per_pixel_effect(
        "tone_mapping",
        title="Tone mapping (Reinhard, ACES filmic, exposure)",
        description=__doc__ or "",
        params=ToneMappingParams,
        function="tone_mapping_effect",
        arguments=(
            ("u_operator", "int"),
            ("u_exposure", "float"),
            ("u_white", "float"),
            ("u_luminance", "vec3"),
        ),
        uniforms=lambda p, scene: {
            "u_operator": OPERATORS[p.operator],
            "u_exposure": p.exposure,
            "u_white": p.white,
            "u_luminance": LUMINANCE,
        },
        fragment="post/tone_mapping.frag",
    )
)
