"""Silhouette method 6, explicit edge detection: every edge of the welded mesh drawn as a line
whose vertices carry both adjacent face normals; a geometry shader keeps it as a silhouette when
one face looks at the eye and the other away, as a crease, border or material edge by the
classes found once in preprocessing (server/render/meshes/edges.py), and widens it to a quad of
its class's width in pixels (core GL promises no line wider than 1 px). Depth-tested against the
surface with a small offset, so hidden edges stay hidden; a centred quad's two halves lie in the
planes of the faces they cover, so the half beside a face that rises toward the eye is not lost
behind it (the whole width shows at the default offset). Silhouettes and creases in one pass:
the lecture's way to draw Gooch's illustrations (black silhouettes, white creases; an edge that
is both is a silhouette).

``crease_angle`` is the angle BETWEEN THE TWO FACE NORMALS (crease when n1·n2 < cos θ; the
lecture's 60°), not the dihedral angle between the surfaces (Blender Line Art's ≈140° is that
one). ``show_classes`` draws every class in its own fixed colour (silhouette red, border green,
crease blue, material orange) to show what the preprocessing found.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import LayerPass, MeshDraw, ProgramSpec, SceneInfo
from ...schema_types import Color, Float, rgb
from ..base import Technique
from ..registry import register
from ..schema_rules import active_when
from .inking import width_field

FILES = ("edges/edge_lines.vert", "edges/edge_lines.geom", "edges/edge_lines.frag")
CLASS_VIEW_COLORS = ("#e8202a", "#1fae4b", "#1f63e8", "#f08a00")  # sil, border, crease, material


class ExplicitEdgesParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    crease_angle: Float = Field(
        60.0,
        gt=0.0,
        lt=180.0,
        description="Crease where the angle between the face normals exceeds this (degrees)",
    )
    silhouettes: bool = Field(True, description="Draw silhouette edges")
    silhouette_color: Color = Field(
        "#111111",
        description="Silhouette colour",
        json_schema_extra=active_when({"silhouettes": True, "show_classes": False}),
    )
    silhouette_width: Float = width_field(3.0, "Silhouette width")
    creases: bool = Field(True, description="Draw crease edges")
    crease_color: Color = Field(
        "#111111",
        description="Crease colour",
        json_schema_extra=active_when({"creases": True, "show_classes": False}),
    )
    crease_width: Float = width_field(2.0, "Crease width")
    borders: bool = Field(True, description="Draw border edges (used by one face)")
    border_color: Color = Field(
        "#111111",
        description="Border colour",
        json_schema_extra=active_when({"borders": True, "show_classes": False}),
    )
    border_width: Float = width_field(2.0, "Border width")
    materials: bool = Field(True, description="Draw material edges (between materials)")
    material_color: Color = Field(
        "#111111",
        description="Material edge colour",
        json_schema_extra=active_when({"materials": True, "show_classes": False}),
    )
    material_width: Float = width_field(2.0, "Material edge width")
    show_classes: bool = Field(
        False, description="Edge-type view: each class in its own colour, whatever is set above"
    )
    depth_offset: Float = Field(
        0.0005, ge=0.0, le=0.05, description="Pull toward the eye (NDC depth) against z-fighting"
    )


def class_styles(p: ExplicitEdgesParams) -> tuple[list[bool], list[str], list[float]]:
    """Per class (silhouette, border, crease, material): drawn, colour, width in px; what the
    GPU pass draws and the vector export (server/worker/vector_job.py) strokes."""
    colors = (
        CLASS_VIEW_COLORS
        if p.show_classes
        else (p.silhouette_color, p.border_color, p.crease_color, p.material_color)
    )
    enabled = [
        p.silhouettes or p.show_classes,
        p.borders or p.show_classes,
        p.creases or p.show_classes,
        p.materials or p.show_classes,
    ]
    widths = [p.silhouette_width, p.border_width, p.crease_width, p.material_width]
    return enabled, list(colors), widths


def build(params: ExplicitEdgesParams, scene: SceneInfo) -> list[LayerPass]:
    p = params
    enabled, colors, widths = class_styles(p)
    lines = MeshDraw(
        ProgramSpec(FILES[0], FILES[2], geometry=FILES[1]),
        geometry="edge_lines",
        uniforms={
            "u_enabled": [int(e) for e in enabled],
            "u_colors": [rgb(c) for c in colors],
            "u_widths": widths,
            "u_depth_offset": p.depth_offset,
        },
        crease_angle=p.crease_angle,
    )
    return [LayerPass("edge_lines", [lines])]


register(
    Technique(
        name="explicit_edges",
        kind="edge",
        title="Edges: explicit edge detection (silhouette, crease, border, material)",
        description=__doc__ or "",
        params=ExplicitEdgesParams,
        build=build,
        shader_files=FILES,
        targets=("edge_lines",),
    )
)
