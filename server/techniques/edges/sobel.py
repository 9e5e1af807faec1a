"""Silhouette method 5, image processing (Card and Mitchell 2002): the G-buffer (view-space
normal in RGB, linear depth in A, rendered to a float texture) through the Sobel filter and
the edges composited over the scene, in one full-screen pass (the separable filter's two steps
are targets of their own for the inspector, drawn only when asked for).

Discontinuities of the normal (creases, and silhouettes against the background) and of the
depth (silhouettes over the object itself) have separate thresholds; each detector and the
whole filter can be switched off. It is Sobel on normal and depth, not on luminance (three.js's
SobelOperatorShader filters luminance: a different thing). Normal magnitudes are measured on
the encoded normal (n * 0.5 + 0.5, so half those of unit vectors), depth ones in view-space
units. The 3x3 footprint makes lines about two pixels wide whatever the size: no width. The
depth test thresholds the depth's first derivative, so a face seen at a grazing angle (whose
depth changes faster than the threshold per pixel) is inked whole, as is a thin, strongly
curved part (the teapot's handle from the side).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import GBUFFER, IMAGE, ProgramSpec, SceneInfo, ScreenPass
from ...schema_types import Color, Float, rgb
from ..base import Technique
from ..registry import register
from ..schema_rules import active_when
from .inking import ink_field

FULLSCREEN = "post/fullscreen.vert"
FILES = ("edges/sobel_horizontal.frag", "edges/sobel_edges.frag", "edges/sobel_composite.frag")


class SobelParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    enabled: bool = Field(True, description="Sobel on/off: off leaves the image as it is")
    use_normal: bool = Field(
        True,
        description="Ink discontinuities of the normal",
        json_schema_extra=active_when({"enabled": True}),
    )
    use_depth: bool = Field(
        True,
        description="Ink discontinuities of the depth",
        json_schema_extra=active_when({"enabled": True}),
    )
    normal_threshold: Float = Field(
        0.8,
        ge=0.0,
        le=8.0,
        description="Normal gradient magnitude over which to ink",
        json_schema_extra=active_when({"enabled": True, "use_normal": True}),
    )
    depth_threshold: Float = Field(
        0.4,
        ge=0.0,
        le=100.0,
        description="Depth gradient magnitude (view-space units)",
        json_schema_extra=active_when({"enabled": True, "use_depth": True}),
    )
    color: Color = ink_field()


def build(params: SobelParams, scene: SceneInfo) -> list[ScreenPass]:
    thresholds = {
        "u_normal_threshold": params.normal_threshold,
        "u_depth_threshold": params.depth_threshold,
        "u_use_normal": params.use_normal,
        "u_use_depth": params.use_depth,
    }
    return [
        # The two steps, for the inspector: nothing reads them, so the frame graph draws them
        # only when one is asked for (the composite computes the same mask itself, in one pass:
        # three full-screen float passes were most of Sobel's cost on llvmpipe).
        ScreenPass(
            "sobel.horizontal",
            ProgramSpec(FULLSCREEN, FILES[0]),
            inputs={"u_gbuffer": GBUFFER},
            dtype="f4",
            outputs=2,
        ),
        ScreenPass(
            "sobel.edges",
            ProgramSpec(FULLSCREEN, FILES[1]),
            inputs={"u_gbuffer": GBUFFER},
            uniforms=thresholds,
            dtype="f4",
        ),
        ScreenPass(
            "sobel",
            ProgramSpec(FULLSCREEN, FILES[2]),
            inputs={"u_image": IMAGE, "u_gbuffer": GBUFFER},
            uniforms={**thresholds, "u_ink": rgb(params.color), "u_enabled": params.enabled},
            advances=True,
        ),
    ]


register(
    Technique(
        name="sobel",
        kind="edge",
        title="Silhouette: image processing (Sobel on normal and depth)",
        description=__doc__ or "",
        params=SobelParams,
        build=build,
        shader_files=(FULLSCREEN, *FILES, "edges/sobel.glsl"),
        targets=("sobel.horizontal", "sobel.edges", "sobel"),
    )
)
