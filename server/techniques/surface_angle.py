"""Silhouette method 1, surface angle: ink where ``|n·v|`` is under a threshold, per fragment.

Trivial and view-dependent, and it fails on large flat faces: a flat face has one n·v, so it is
either all ink or none (the lecture: it worked on about a quarter of the models in Cel Damage).
The stroke is as wide as the band of the surface within the threshold, so it follows curvature:
no pixel width can be promised.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ..render.plan import LayerPass, MeshDraw, ProgramSpec, SceneInfo
from ..schema_types import Color, Float, rgb
from . import register
from .base import Technique
from .inking import MESH_VERT, ink_field


class SurfaceAngleParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    threshold: Float = Field(
        0.25, ge=0.0, le=1.0, description="Ink where |n·v| is below this (0: none, 1: all)"
    )
    color: Color = ink_field()


def build(params: SurfaceAngleParams, scene: SceneInfo) -> list[LayerPass]:
    draw = MeshDraw(
        ProgramSpec(MESH_VERT, "edges/surface_angle.frag"),
        uniforms={"u_ink": rgb(params.color), "u_threshold": params.threshold},
        # Only faces where |n·v| can fall under the threshold ink (occlusion is the scene's
        # depth buffer's, so the rest need not be drawn).
        view_cull=("grazing", params.threshold),
    )
    return [LayerPass("surface_angle", [draw])]


register(
    Technique(
        name="surface_angle",
        kind="edge",
        title="Silhouette: surface angle",
        description=__doc__ or "",
        params=SurfaceAngleParams,
        build=build,
        shader_files=(MESH_VERT, "edges/surface_angle.frag"),
        targets=("surface_angle",),
    )
)
