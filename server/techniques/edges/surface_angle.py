"""Silhouette method 1, surface angle: ink where ``|n·v|`` is under a threshold, per fragment.

Trivial and view-dependent, and it fails on large flat faces: a flat face has one n·v, so it is
either all ink or none (the lecture: it worked on about a quarter of the models in Cel Damage).
The stroke is as wide as the band of the surface within the threshold, so it follows curvature:
no pixel width can be promised.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import MeshDraw, ProgramSpec
from ...schema_types import Color, Float, rgb
from ..registry import register
from .inking import MESH_VERT, ink_field, ink_layer


class SurfaceAngleParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    threshold: Float = Field(
        0.25, ge=0.0, le=1.0, description="Ink where |n·v| is below this (0: none, 1: all)"
    )
    color: Color = ink_field()


def grazing(params: SurfaceAngleParams, program: ProgramSpec) -> MeshDraw:
    return MeshDraw(
        program,
        uniforms={"u_ink": rgb(params.color), "u_threshold": params.threshold},
        # Only faces where |n·v| can fall under the threshold ink (occlusion is the scene's
        # depth buffer's, so the rest need not be drawn).
        view_cull=("grazing", params.threshold),
    )


register(
    ink_layer(
        "surface_angle",
        title="Silhouette: surface angle",
        description=__doc__ or "",
        params=SurfaceAngleParams,
        vertex=MESH_VERT,
        fragment="edges/surface_angle.frag",
        draw=grazing,
    )
)
