"""Silhouette method 4, shell expansion (the inverted hull): the mesh pushed out along its
vertex normals by ``width`` pixels on screen and only the shell's back faces drawn in ink, so
the shell shows as a rim around the surface.

Shared vertices need identical normals. With the shading normals of a hard-edged mesh (a cube
with flat normals) each face's copy moves its own way and the shell tears open at the corners
(three.js #19096): ``outline_normals: shading`` shows that gap; ``smooth`` (the default, the
usual fix) pushes along a separate outline normal, averaged per welded position, so the shell
stays closed. The width is honoured at any output size, measured outward from the silhouette.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import MeshDraw, ProgramSpec
from ...schema_types import Color, Float
from ..registry import register
from .inking import OFFSET_VERT, ink_field, ink_layer, silhouette_band, width_field


class ShellParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    width: Float = width_field()
    outline_normals: Literal["smooth", "shading"] = Field(
        "smooth",
        description="smooth: one outline normal per welded position (closed shell); shading: "
        "the mesh's own normals (opens gaps at hard corners)",
    )
    color: Color = ink_field()


def hull(params: ShellParams, program: ProgramSpec) -> MeshDraw:
    geometry = "smooth_mesh" if params.outline_normals == "smooth" else "mesh"
    return silhouette_band(program, geometry, params.color, params.width)


register(
    ink_layer(
        "shell",
        title="Silhouette: shell expansion (inverted hull)",
        description=__doc__ or "",
        params=ShellParams,
        vertex=OFFSET_VERT,
        draw=hull,
    )
)
