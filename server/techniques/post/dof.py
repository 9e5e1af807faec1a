"""Depth of field from the G-buffer's depth, two passes.

(1) ``dof.coc``, the circle of confusion per pixel by the thin-lens formula: a point at view
depth S seen through a lens of focal length f and aperture diameter A focused at S₁ images to
a disc of diameter c = A · f / (S₁ − f) · |S − S₁| / S. The lens constant A·f/(S₁ − f) is the
disc of a point at infinity (S → ∞); it is the parameter ``aperture``, in pixels, so that
c = aperture · |S − S₁| / S and the blur radius is min(c / 2, ``max_radius``). S comes from the
G-buffer's linear depth d: S = near + d · (far − near) (the background is at the far plane).
The target shows the radius as grey (radius / max_radius) and holds it in pixels in alpha.

(2) ``dof``, a gather over the disc of radius ``max_radius``: a sample at offset o is averaged
in when |o| ≤ min(r(pixel), r(sample)). The min keeps a sharp object from bleeding into the
blurred background behind it and a blurred background from bleeding onto the sharp object;
its known cost: a blurred foreground's edge stays hard over a sharp background. (2r+1)² taps.
Shaders: post/dof_coc.frag, post/dof.frag.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import GBUFFER, ProgramSpec, SceneInfo, ScreenPass
from ...schema_types import Float, Int
from ..base import Technique
from ..registry import register
from .common import SCREEN_QUAD, SOURCE_LIB, Addressing, addressing_field, image_pass

COC = "post/dof_coc.frag"
GATHER = "post/dof.frag"
MAX_RADIUS = 12


class DofParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    focus_distance: Float = Field(
        3.6, gt=0.0, le=10000.0, description="S₁: the view depth in focus (world units)"
    )
    aperture: Float = Field(
        12.0,
        ge=0.0,
        le=256.0,
        description="A·f/(S₁−f): the blur diameter of a point at infinity, in pixels",
    )
    max_radius: Int = Field(
        6, ge=1, le=MAX_RADIUS, description="Largest blur radius in pixels (the gather's reach)"
    )
    addressing: Addressing = addressing_field()


def build(params: DofParams, scene: SceneInfo) -> list[ScreenPass]:
    coc = ScreenPass(
        "dof.coc",
        ProgramSpec(SCREEN_QUAD, COC),
        inputs={"u_gbuffer": GBUFFER},
        uniforms={
            "u_focus": params.focus_distance,
            "u_aperture": params.aperture,
            "u_max_radius": float(params.max_radius),
        },
        dtype="f4",
    )
    gather = image_pass(
        "dof",
        GATHER,
        params.addressing,
        inputs={"u_coc": "dof.coc"},
        defines={"MAX_RADIUS": params.max_radius},
        dtype="f4" if scene.hdr else "f1",
    )
    return [coc, gather]


register(
    Technique(
        name="dof",
        kind="post",
        title="Depth of field (thin-lens circle of confusion, gather)",
        description=__doc__ or "",
        params=DofParams,
        build=build,
        shader_files=(SCREEN_QUAD, COC, GATHER, SOURCE_LIB),
        targets=("dof.coc", "dof"),
    )
)
