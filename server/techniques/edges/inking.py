"""What the edge (inking) techniques share: the ink colour and width fields and the shader
files. (Ink layers are depth-tested against the scene pass's own depth buffer: see
server/render/passes/layer.py.)

Widths are in output pixels. The methods that draw geometry moved on screen (edge and shell
expansion, explicit edges) honour them at any output size; back-face biasing, the surface angle
and the image-space Sobel cannot: their stroke follows the mesh's slopes, its curvature and the
filter's 3x3 footprint (see each module).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pydantic import BaseModel, Field

from ...render.plan import Geometry, LayerPass, MeshDraw, ProgramSpec, SceneInfo
from ...schema_types import rgb
from ..base import Technique

MESH_VERT = "scene/mesh.vert"
INK_FRAG = "edges/ink.frag"
OFFSET_VERT = "edges/screen_offset.vert"
MAX_WIDTH = 32.0


def ink_field(default: str = "#111111") -> Any:
    return Field(default, description="Ink colour of the lines")


def width_field(default: float = 3.0, what: str = "Line width") -> Any:
    return Field(default, ge=0.5, le=MAX_WIDTH, description=f"{what} in output pixels")


def silhouette_band(program: ProgramSpec, geometry: Geometry, color: str, width: float) -> MeshDraw:
    """The back faces of a surface moved out by ``width`` pixels (the shell's, the edge
    expansion's), in ink: only the band beyond the silhouette can show, so only it is drawn."""
    return MeshDraw(
        program,
        geometry=geometry,
        uniforms={"u_ink": rgb(color), "u_width": width},
        cull="front",
        view_cull="silhouette",
    )


def ink_layer(
    name: str,
    *,
    title: str,
    description: str,
    params: type[BaseModel],
    vertex: str,
    draw: Callable[[Any, ProgramSpec], MeshDraw],
    fragment: str = INK_FRAG,
) -> Technique:
    """An edge technique that is one ink layer over the scene (depth-tested against its depth
    buffer): ``draw(params, program)`` makes its mesh draw with the program of ``vertex`` and
    ``fragment``; its target and layer are NAME, its shader files those two stages."""
    program = ProgramSpec(vertex, fragment)

    def build(p: Any, scene: SceneInfo) -> list[LayerPass]:
        return [LayerPass(name, [draw(p, program)])]

    return Technique(
        name=name,
        kind="edge",
        title=title,
        description=description,
        params=params,
        build=build,
        shader_files=(vertex, fragment),
        targets=(name,),
    )
