"""Silhouette method 3, edge expansion: every face moved out along its own face normal (not the
vertex normal) by ``width`` pixels' worth of world units at its depth, new quads and fans
filling the gaps this opens at convex edges and vertices, and the back faces of all that drawn
in ink.

The move is in 3D, so the expanded surface is a true offset of the mesh: its back faces lie
behind the surface everywhere but beyond the silhouette, where they show as a band ``width``
pixels wide at any output size. (Moved in screen x/y only, they kept the surface's own depth
and the faces that fold over at concave edges fought it for the pixel: ink all over a torus's
hole.) Unlike the shell it needs no shared normals, so it stays closed on hard-edged meshes; the
price is the extra geometry (two triangles per convex edge).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from ...render.plan import MeshDraw, ProgramSpec
from ...schema_types import Color, Float
from ..registry import register
from .inking import ink_field, ink_layer, silhouette_band, width_field

FACE_OFFSET_VERT = "edges/face_offset.vert"


class EdgeExpansionParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    width: Float = width_field()
    color: Color = ink_field()


def expanded(params: EdgeExpansionParams, program: ProgramSpec) -> MeshDraw:
    return silhouette_band(program, "expansion", params.color, params.width)


register(
    ink_layer(
        "edge_expansion",
        title="Silhouette: edge expansion",
        description=__doc__ or "",
        params=EdgeExpansionParams,
        vertex=FACE_OFFSET_VERT,
        draw=expanded,
    )
)
