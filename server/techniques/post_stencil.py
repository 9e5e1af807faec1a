"""Stencil-selected effects: effect areas are marked in a stencil buffer (a raw-GL
GL_DEPTH24_STENCIL8 attachment: moderngl has no stencil) by geometry (a rectangle, a disc, the
object from the G-buffer, the water plane), each with its value 1..255; one pass copies the
image where the stencil is 0, then one pass per value applies that value's effect only where
the stencil equals it, so several effects share one frame and each costs only its area.

Targets: ``stencil.mask`` the stencil buffer shown as colours (each area painted in its own
colour, its value in alpha), ``stencil`` the result. Effects: blur (single-pass Gaussian,
``blur_radius``), sepia, black & white (Rec. 601), contrast (``contrast`` about mid grey),
ripple (the heat ripple's travelling waves over pixel coordinates, ``ripple_*``; with
``ripple_area_aware`` a perturbed sample outside the area is not taken, the stencil form of
the ripple's depth-aware fix), identity (a plain copy: the stencil path with nothing to do).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from ..render.plan import GBUFFER, IMAGE, ProgramSpec, SceneInfo, ScreenPass, StencilUse
from ..schema_types import Float, Int
from . import register
from .base import Technique
from .post_blur import BlurParams
from .post_blur import build as build_blur
from .post_common import SCREEN_QUAD, SOURCE_LIB, Addressing, addressing_field, image_pass
from .post_contrast import FRAGMENT as CONTRAST
from .post_grayscale import FRAGMENT as GRAYSCALE
from .post_grayscale import LUMA
from .post_sepia import FRAGMENT as SEPIA
from .schema_rules import active_when

MARK_VERTEX = "post/ripple_water.vert"
MARK = "post/stencil_mark.frag"
COPY = "post/copy.frag"
RIPPLE = "post/stencil_ripple.frag"
WAVE_LIB = "post/ripple_wave.glsl"
MASK = "stencil.mask"
GROUP = "stencil"
Effect = Literal["blur", "sepia", "grayscale", "contrast", "ripple", "identity"]
SHAPES = {"rect": 0, "circle": 1, "object": 2, "water": 3}
DEPTH_SHAPES = ("object", "water")
# The mask view's colour per value: a few distinct hues, repeating.
PALETTE = [(1.0, 0.2, 0.2), (0.2, 0.8, 0.2), (0.25, 0.4, 1.0), (1.0, 0.85, 0.1), (0.9, 0.3, 0.9)]


class Area(BaseModel):
    model_config = ConfigDict(extra="forbid")

    shape: Literal["rect", "circle", "object", "water"] = Field(
        "rect", description="What marks the area: a rectangle, a disc, the object, the water"
    )
    rect: tuple[Float, Float, Float, Float] = Field(
        (0.25, 0.25, 0.75, 0.75),
        description="rect: x0, y0, x1, y1 in image coordinates 0..1, origin top-left",
        json_schema_extra=active_when({"shape": "rect"}),
    )
    circle: tuple[Float, Float, Float] = Field(
        (0.5, 0.5, 0.25),
        description="circle: centre x, y (0..1, top-left) and radius (heights)",
        json_schema_extra=active_when({"shape": "circle"}),
    )
    level: Float = Field(
        -0.6,
        ge=-10.0,
        le=10.0,
        description="water: height of the plane",
        json_schema_extra=active_when({"shape": "water"}),
    )
    value: Int = Field(1, ge=1, le=255, description="Stencil value written for this area")
    effect: Effect = Field("blur", description="The effect applied where the stencil is value")

    @field_validator("rect")
    @classmethod
    def _rect(cls, v: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
        if not all(0.0 <= c <= 1.0 for c in v) or v[0] >= v[2] or v[1] >= v[3]:
            raise ValueError("rect is x0 < x1, y0 < y1, all within 0..1")
        return v

    @field_validator("circle")
    @classmethod
    def _circle(cls, v: tuple[float, float, float]) -> tuple[float, float, float]:
        if not (0.0 <= v[0] <= 1.0 and 0.0 <= v[1] <= 1.0 and 0.0 < v[2] <= 2.0):
            raise ValueError("circle centre within 0..1, radius within (0, 2]")
        return v


class StencilParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    areas: list[Area] = Field(
        default_factory=lambda: [Area()], max_length=8, description="The marked areas, in order"
    )
    blur_radius: Int = Field(3, ge=1, le=8, description="Radius of the blur effect")
    contrast: Float = Field(1.6, ge=0.0, le=10.0, description="Slope of the contrast effect")
    ripple_amplitude: Float = Field(
        3.0, ge=0.0, le=64.0, description="Ripple effect: largest perturbation, in pixels"
    )
    ripple_wavelength: Float = Field(
        24.0, ge=1.0, le=4096.0, description="Ripple effect: wavelength in pixels"
    )
    ripple_speed: Float = Field(
        1.0, ge=-20.0, le=20.0, description="Ripple effect: wave cycles per second (0: still)"
    )
    ripple_area_aware: bool = Field(
        True,
        description="Ripple effect: never sample outside the area (off shows the artefact: "
        "what borders the area bleeds into the ripples)",
    )
    addressing: Addressing = addressing_field()

    @field_validator("areas")
    @classmethod
    def _one_effect_per_value(cls, areas: list[Area]) -> list[Area]:
        chosen: dict[int, str] = {}
        for i, area in enumerate(areas):
            if chosen.setdefault(area.value, area.effect) != area.effect:
                raise ValueError(
                    f"areas[{i}].value {area.value} already selects {chosen[area.value]!r}: "
                    "one effect per stencil value"
                )
        return areas


def _effect_pass(effect: str, value: int, params: StencilParams) -> ScreenPass:
    a = params.addressing
    if effect == "ripple":
        uniforms = {
            "u_value": float(value),
            "u_amplitude": params.ripple_amplitude,
            "u_wavelength": params.ripple_wavelength,
            "u_speed": params.ripple_speed,
            "u_area_aware": params.ripple_area_aware,
        }
        return image_pass("x", RIPPLE, a, uniforms=uniforms, inputs={"u_mask": MASK})
    if effect == "blur":
        blur = BlurParams(form="single_pass", radius=params.blur_radius, addressing=a)
        return build_blur(blur, SceneInfo(1, 1, 1))[0]
    if effect == "sepia":
        return image_pass("x", SEPIA, a, uniforms={"u_amount": 1.0})
    if effect == "grayscale":
        return image_pass("x", GRAYSCALE, a, uniforms={"u_luma": LUMA["rec601"], "u_amount": 1.0})
    if effect == "contrast":
        uniforms = {"u_contrast": params.contrast, "u_pivot": 0.5, "u_brightness": 0.0}
        return image_pass("x", CONTRAST, a, uniforms=uniforms)
    return image_pass("x", COPY, a)


def build(params: StencilParams, scene: SceneInfo) -> list[ScreenPass]:
    passes: list[ScreenPass] = []
    for i, area in enumerate(params.areas):
        uniforms = {
            "u_shape": SHAPES[area.shape],
            "u_rect": area.rect,
            "u_circle": area.circle,
            "u_water_level": area.level,
            "u_water_extent": 1.0e6,
            "u_mark_color": PALETTE[(area.value - 1) % len(PALETTE)],
            "u_value": float(area.value),
        }
        passes.append(
            ScreenPass(
                MASK,
                ProgramSpec(MARK_VERTEX, MARK),
                # Only the object and the water read depth: a frame of rectangles and discs
                # needs no G-buffer pass (a whole mesh draw, most of the stencil path's cost).
                inputs={"u_gbuffer": GBUFFER} if area.shape in DEPTH_SHAPES else {},
                uniforms=uniforms,
                stencil=StencilUse(GROUP, area.value, "mark", clear=i == 0),
            )
        )
    copy = image_pass("stencil", COPY, params.addressing, source=IMAGE, advances=False)
    passes.append(replace(copy, stencil=StencilUse(GROUP, 0, "equal", clear=True)))
    effects: dict[int, str] = {}
    for area in params.areas:
        effects.setdefault(area.value, area.effect)
    for value, effect in effects.items():
        step = _effect_pass(effect, value, params)
        passes.append(
            replace(step, name="stencil", advances=False, stencil=StencilUse(GROUP, value, "equal"))
        )
    passes[-1] = replace(passes[-1], advances=True)
    return passes


register(
    Technique(
        name="stencil",
        kind="post",
        title="Stencil-selected effects",
        description=__doc__ or "",
        params=StencilParams,
        build=build,
        shader_files=(SCREEN_QUAD, MARK_VERTEX, MARK, COPY, RIPPLE, WAVE_LIB, SOURCE_LIB),
        targets=(MASK, "stencil"),
    )
)
