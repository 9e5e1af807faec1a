"""Silhouette method 2, back-face biasing: after the front faces, the back faces are drawn in
the ink colour, moved toward the eye, so they show just beyond the silhouette.

Two biases, because the right one depends on the slopes of both faces at the silhouette:
``constant`` moves every back-face vertex toward the eye by ``delta`` world units (the lecture's
small delta: too small and the line breaks where the back face is steep, too large and back
faces poke through thin parts); ``slope`` uses glPolygonOffset(-factor, -units), which adds
``factor`` times the face's depth slope plus ``units`` of depth resolution, so steep back faces
get more. The line width follows those slopes: no pixel width can be promised.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import MeshDraw, ProgramSpec
from ...schema_types import Color, Float, rgb
from ..registry import register
from ..schema_rules import active_when
from .inking import ink_field, ink_layer

BIASED_VERT = "edges/biased.vert"


# The polygon offset's fields: only the slope bias uses them.
WHEN_SLOPE = active_when({"bias": "slope"})


class BackfaceParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    bias: Literal["constant", "slope"] = Field(
        "slope",
        description="constant: move back faces toward the eye by delta; "
        "slope: glPolygonOffset(-factor, -units), scaled by each face's depth slope",
    )
    delta: Float = Field(
        0.04,
        ge=0.0,
        le=1.0,
        description="constant bias, world units",
        json_schema_extra=active_when({"bias": "constant"}),
    )
    factor: Float = Field(
        4.0,
        ge=0.0,
        le=64.0,
        description="slope bias: polygon offset factor",
        json_schema_extra=WHEN_SLOPE,
    )
    units: Float = Field(
        4.0,
        ge=0.0,
        le=4096.0,
        description="slope bias: polygon offset units",
        json_schema_extra=WHEN_SLOPE,
    )
    color: Color = ink_field()


def back_faces(params: BackfaceParams, program: ProgramSpec) -> MeshDraw:
    # The scene's depth is the front surface's: the biased back faces show only where they come
    # in front of it, near the silhouette.
    constant = params.bias == "constant"
    return MeshDraw(
        program,
        uniforms={"u_ink": rgb(params.color), "u_bias": params.delta if constant else 0.0},
        cull="front",  # draw only the back faces
        polygon_offset=(0.0, 0.0) if constant else (-params.factor, -params.units),
    )


register(
    ink_layer(
        "backface",
        title="Silhouette: back-face biasing",
        description=__doc__ or "",
        params=BackfaceParams,
        vertex=BIASED_VERT,
        draw=back_faces,
    )
)
