"""Sepia: colour-space conversion by the customary sepia-tone matrix
(R' = .393R + .769G + .189B, G' = .349R + .686G + .168B, B' = .272R + .534G + .131B),
clamped to 0..1 on an 8-bit frame (on an HDR frame only below, at 0: values over 1 survive to
the tone mapper) and mixed from the input by ``amount``. One full-screen pass
(shaders/post/sepia.frag)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from ...schema_types import Float
from ..registry import register
from .common import Addressing, addressing_field, amount_field, ceiling, per_pixel_effect

# Rows give R', G', B' (the shader's mat3 holds the transpose: GLSL constructs by columns).
SEPIA = ((0.393, 0.769, 0.189), (0.349, 0.686, 0.168), (0.272, 0.534, 0.131))


class SepiaParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    amount: Float = amount_field()
    addressing: Addressing = addressing_field()


register(
    per_pixel_effect(
        "sepia",
        title="Sepia tone",
        description=__doc__ or "",
        params=SepiaParams,
        function="sepia_effect",
        arguments=(("u_amount", "float"), ("u_ceiling", "float")),
        uniforms=lambda p, scene: {"u_amount": p.amount, "u_ceiling": ceiling(scene)},
        fragment="post/sepia.frag",
    )
)
