"""Silhouette method 3, edge expansion: every face moved out along its own face normal (not the
vertex normal) by ``width`` pixels on screen, new quads filling the gap that opens along each
edge between its two faces' moved copies, and the back faces of all that drawn in ink.

Unlike the shell it needs no shared normals, so it stays closed on hard-edged meshes; the
price is the extra geometry (two triangles per interior edge). The width is honoured at any
output size, measured outward from the silhouette.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from ..render.plan import LayerPass, MeshDraw, ProgramSpec, SceneInfo
from ..schema_types import Color, Float, rgb
from . import register
from .base import Technique
from .inking import INK_FRAG, OFFSET_VERT, ink_field, width_field


class EdgeExpansionParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    width: Float = width_field()
    color: Color = ink_field()


def build(params: EdgeExpansionParams, scene: SceneInfo) -> list[LayerPass]:
    expanded = MeshDraw(
        ProgramSpec(OFFSET_VERT, INK_FRAG),
        geometry="expansion",
        uniforms={"u_ink": rgb(params.color), "u_width": params.width},
        cull="front",
    )
    return [LayerPass("edge_expansion", [expanded])]


register(
    Technique(
        name="edge_expansion",
        kind="edge",
        title="Silhouette: edge expansion",
        description=__doc__ or "",
        params=EdgeExpansionParams,
        build=build,
        shader_files=(OFFSET_VERT, INK_FRAG),
        targets=("edge_expansion",),
    )
)
