"""Heat ripple, the lecture's four passes: (1) the scene to a texture (``ripple.scene``);
(2) the water surface to a second texture holding a perturbation vector instead of a colour,
cleared to (0, 0) (``ripple.water``: RG the offset in pixels, B the water's mask, A its depth);
(3) the final image sampling the scene at the perturbed coordinate (``ripple.refract``);
(4) the water drawn over the result (``ripple``).

The water is the plane y = ``level`` (world units; meshes fill the unit sphere), a square of
half size ``extent``, found per pixel from the view ray and hidden behind nearer geometry by the
G-buffer depth. The perturbation is two travelling sine waves,
offset = amplitude·(sin(q.x + q.y/2 + φ), cos(q.y − 0.3·q.x + 1.3·φ)) with q = 2π·xz/wavelength
and φ = 2π·speed·time, so it moves with the render's time (the page's scrub, the stream).

The lecture's artefact: objects out of the water bleed into the ripples (a perturbed sample
lands on them). ``depth_aware`` fixes it: a sample nearer than the water surface is in front
of the water, not under it, and the unperturbed pixel is used instead.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import GBUFFER, IMAGE, ProgramSpec, SceneInfo, ScreenPass
from ...schema_types import Color, Float, rgb
from ..base import Technique
from ..registry import register
from .common import (
    SCREEN_QUAD,
    SOURCE_LIB,
    Addressing,
    addressing_field,
    image_pass,
)

WATER_VERTEX = "post/ripple_water.vert"
FILES = (
    "post/copy.frag",
    "post/ripple_water.frag",
    "post/ripple_refract.frag",
    "post/ripple_over.frag",
)
WATER_LIB = "post/water.glsl"
WAVE_LIB = "post/ripple_wave.glsl"


class RippleParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    level: Float = Field(-0.6, ge=-10.0, le=10.0, description="Height of the water plane (world)")
    extent: Float = Field(3.0, gt=0.0, le=100.0, description="Half size of the square pool (world)")
    amplitude: Float = Field(
        4.0, ge=0.0, le=64.0, description="Largest perturbation of the sample, in pixels"
    )
    wavelength: Float = Field(
        0.35, gt=0.0, le=10.0, description="Wavelength of the ripples (world)"
    )
    speed: Float = Field(
        1.0, ge=-20.0, le=20.0, description="Wave cycles per second of render time (0: still)"
    )
    depth_aware: bool = Field(
        True,
        description="The fix: never sample what lies in front of the water (off shows the "
        "lecture's artefact, objects out of the water bleeding into the ripples)",
    )
    color: Color = Field("#2a6f97", description="Colour of the water drawn over (pass 4)")
    opacity: Float = Field(0.35, ge=0.0, le=1.0, description="Opacity of the water drawn over")
    addressing: Addressing = addressing_field()


def build(params: RippleParams, scene: SceneInfo) -> list[ScreenPass]:
    hdr = "f4" if scene.hdr else "f1"  # the copies keep an HDR image's values over 1
    water = ScreenPass(
        "ripple.water",
        ProgramSpec(WATER_VERTEX, FILES[1]),
        inputs={"u_gbuffer": GBUFFER},
        uniforms={
            "u_water_level": params.level,
            "u_water_extent": params.extent,
            "u_amplitude": params.amplitude,
            "u_wavelength": params.wavelength,
            "u_speed": params.speed,
        },
        dtype="f4",
    )
    return [
        image_pass(
            "ripple.scene", FILES[0], params.addressing, source=IMAGE, advances=False, dtype=hdr
        ),
        water,
        image_pass(
            "ripple.refract",
            FILES[2],
            params.addressing,
            source="ripple.scene",
            inputs={"u_water": "ripple.water", "u_gbuffer": GBUFFER},
            uniforms={"u_depth_aware": params.depth_aware},
            advances=False,
            dtype=hdr,
        ),
        image_pass(
            "ripple",
            FILES[3],
            params.addressing,
            source="ripple.refract",
            inputs={"u_water": "ripple.water"},
            uniforms={"u_water_color": rgb(params.color), "u_opacity": params.opacity},
        ),
    ]


register(
    Technique(
        name="ripple",
        kind="post",
        title="Heat ripple (four passes, water perturbation)",
        description=__doc__ or "",
        params=RippleParams,
        build=build,
        shader_files=(SCREEN_QUAD, WATER_VERTEX, *FILES, WATER_LIB, WAVE_LIB, SOURCE_LIB),
        targets=("ripple.scene", "ripple.water", "ripple.refract", "ripple"),
    )
)
