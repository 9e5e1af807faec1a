"""Stencil-selected effects: effect areas are marked in a stencil buffer (a raw-GL
GL_DEPTH24_STENCIL8 attachment: moderngl has no stencil) by geometry (a rectangle, a disc, the
object from the G-buffer, the water plane), each with its value 1..255; one pass copies the
image where the stencil is 0, then one pass per value applies that value's effect only where
the stencil equals it, so several effects share one frame and each costs only its area.

An area's effect is any post technique of the registry (not stencil itself), built by that
technique from its own parameters (the area's ``params``, over the technique's defaults): its
last pass, the one that writes the image, is drawn through the stencil; its earlier passes
(a separable blur's horizontal pass, a bloom's bright pass) run over the whole image as
``stencil.vVALUE.NAME``. Shorthands kept from before areas took parameters: ``blur`` starts
single-pass at ``blur_radius``, ``contrast`` at slope ``contrast`` about mid grey, ``grayscale``
with Rec. 601; ``ripple`` is the stencil's own effect (the heat ripple's travelling waves over
pixel coordinates, ``ripple_*``; with ``ripple_area_aware`` a perturbed sample outside the area
is not taken, the stencil form of the ripple's depth-aware fix), not the water ripple;
``identity`` is a plain copy (the stencil path with nothing to do). ``addressing`` is every
effect's unless its params say otherwise.

Targets: ``stencil.mask`` the stencil buffer shown as colours (each area painted in its own
colour, its value in alpha), ``stencil`` the result, and each effect's earlier passes.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from ...render.plan import GBUFFER, IMAGE, ProgramSpec, SceneInfo, ScreenPass, StencilUse
from ...schema_types import Float, Int
from ..base import Technique
from ..registry import REGISTRY, by_kind, register
from ..schema_rules import active_when
from .common import SCREEN_QUAD, SOURCE_LIB, Addressing, addressing_field, image_pass

MARK_VERTEX = "post/ripple_water.vert"
MARK = "post/stencil_mark.frag"
COPY = "post/copy.frag"
RIPPLE = "post/stencil_ripple.frag"
WAVE_LIB = "post/ripple_wave.glsl"
MASK = "stencil.mask"
GROUP = "stencil"
NAME = "stencil"
OWN_EFFECTS = ("ripple", "identity")  # the stencil's own; every other name is a technique
SHORTHANDS = ("blur", "contrast", "grayscale")  # techniques whose start differs from defaults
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
    effect: str = Field(
        "blur",
        pattern=r"^[a-z][a-z0-9_]{0,63}$",
        description="The effect applied where the stencil is value: a post technique "
        "(its parameters in params), or the stencil's own ripple or identity",
        json_schema_extra=lambda schema: schema.update(enum=list(effect_names())),
    )
    params: dict[str, Any] = Field(
        default_factory=dict,
        description="The effect technique's parameters (over its defaults); an area of the same "
        "value shares its first area's effect",
    )

    @field_validator("effect")
    @classmethod
    def _known_effect(cls, v: str) -> str:
        if v not in effect_names():
            raise ValueError(f"unknown effect {v!r}; known: {', '.join(effect_names())}")
        return v

    @model_validator(mode="after")
    def _effect_params(self) -> Area:
        if self.effect in OWN_EFFECTS:
            if self.params:
                raise ValueError(f"the {self.effect} effect takes its parameters from the stencil")
            return self
        try:
            REGISTRY[self.effect].params.model_validate(self.params)
        except ValidationError as exc:
            first = exc.errors()[0]
            where = ".".join(str(p) for p in ("params", *first["loc"]))
            raise ValueError(f"{where}: {first['msg']}") from None
        return self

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
        chosen: dict[int, tuple[str, dict[str, Any]]] = {}
        for i, area in enumerate(areas):
            first = chosen.setdefault(area.value, (area.effect, area.params))
            if first != (area.effect, area.params):
                raise ValueError(
                    f"areas[{i}].value {area.value} already selects {first[0]!r} with other "
                    "parameters: one effect per stencil value"
                )
        return areas

    @model_validator(mode="after")
    def _effects_build(self) -> StencilParams:
        # An area's params passed over the technique's defaults; the effect is built over the
        # stencil's shorthand (blur: single_pass at blur_radius), which they may clash with.
        for i, area in enumerate(self.areas):
            if area.effect in OWN_EFFECTS:
                continue
            try:
                effect_params(area, self)
            except ValidationError as exc:
                first = exc.errors()[0]
                where = ".".join(str(p) for p in (f"areas[{i}].params", *first["loc"]))
                raise ValueError(f"{where}: {first['msg']}") from None
        return self


def effect_names() -> tuple[str, ...]:
    """What an area may apply: every post technique but the stencil, and its own effects."""
    names = [t.name for t in by_kind("post") if t.name not in (NAME, *OWN_EFFECTS)]
    return (*names, *OWN_EFFECTS)


def effect_params(area: Area, params: StencilParams) -> BaseModel:
    """The area's effect technique's parameters: its defaults, the stencil's shorthand for it,
    the stencil's addressing, then the area's own."""
    start: dict[str, Any] = {"addressing": params.addressing}
    if area.effect == "blur":
        start |= {"form": "single_pass", "radius": params.blur_radius}
    elif area.effect == "contrast":
        start |= {"contrast": params.contrast, "pivot": 0.5, "brightness": 0.0}
    elif area.effect == "grayscale":
        start |= {"weights": "rec601"}
    model = REGISTRY[area.effect].params
    if "addressing" not in model.model_fields:
        del start["addressing"]
    return model.model_validate({**start, **area.params})


def effects(params: StencilParams) -> dict[int, Area]:
    """The first area of each value: its effect is the value's."""
    out: dict[int, Area] = {}
    for area in params.areas:
        out.setdefault(area.value, area)
    return out


def area_box(area: Area, width: int, height: int) -> tuple[int, int, int, int] | None:
    """The pixels an area can mark, as a scissor box (x, y, w, h from the bottom-left), one
    pixel of margin; None for the object and the water, which can be anywhere."""
    if area.shape == "rect":
        x0, y0, x1, y1 = area.rect
    elif area.shape == "circle":
        cx, cy, r = area.circle
        rx = r * height / width  # the radius is in image heights
        x0, y0, x1, y1 = cx - rx, cy - r, cx + rx, cy + r
    else:
        return None
    left = max(0, int(x0 * width) - 1)
    right = min(width, int(x1 * width) + 2)
    bottom = max(0, int((1.0 - y1) * height) - 1)  # image y runs down, GL's up
    top = min(height, int((1.0 - y0) * height) + 2)
    return (left, bottom, max(0, right - left), max(0, top - bottom))


def union_box(boxes: list[tuple[int, int, int, int] | None]) -> tuple[int, int, int, int] | None:
    if not boxes or any(b is None for b in boxes):
        return None
    x0 = min(b[0] for b in boxes if b)
    y0 = min(b[1] for b in boxes if b)
    x1 = max(b[0] + b[2] for b in boxes if b)
    y1 = max(b[1] + b[3] for b in boxes if b)
    return (x0, y0, x1 - x0, y1 - y0)


def prefix(value: int) -> str:
    return f"{NAME}.v{value}."


def target_names(params: StencilParams) -> tuple[str, ...]:
    names = [MASK]
    for value, area in effects(params).items():
        if area.effect not in OWN_EFFECTS:
            made = REGISTRY[area.effect].target_names(effect_params(area, params))
            # A post technique's last target is the one that writes the image (tested).
            names += [prefix(value) + t for t in made[:-1]]
    return (*names, NAME)


def _effect_passes(
    value: int, area: Area, params: StencilParams, scene: SceneInfo, box: object
) -> list:
    """The area's effect as passes: earlier ones full-screen, the last through the stencil,
    scissored to ``box`` (its areas' bounding box) so it shades only what it may change."""
    a = params.addressing
    stencil = StencilUse(GROUP, value, "equal")
    if area.effect == "ripple":
        uniforms = {
            "u_value": float(value),
            "u_amplitude": params.ripple_amplitude,
            "u_wavelength": params.ripple_wavelength,
            "u_speed": params.ripple_speed,
            "u_area_aware": params.ripple_area_aware,
        }
        step = image_pass(NAME, RIPPLE, a, uniforms=uniforms, inputs={"u_mask": MASK})
        return [replace(step, advances=False, stencil=stencil, scissor=box)]
    if area.effect == "identity":
        step = image_pass(NAME, COPY, a)
        return [replace(step, advances=False, stencil=stencil, scissor=box, per_pixel=True)]
    built = list(REGISTRY[area.effect].build(effect_params(area, params), scene))
    *earlier, last = built
    own = {p.name for p in earlier}
    out = []
    for p in earlier:
        inputs = {k: prefix(value) + v if v in own else v for k, v in p.inputs.items()}
        out.append(replace(p, name=prefix(value) + p.name, inputs=inputs, advances=False))
    inputs = {k: prefix(value) + v if v in own else v for k, v in last.inputs.items()}
    step = replace(last, name=NAME, inputs=inputs, advances=False, stencil=stencil, scissor=box)
    per_pixel = REGISTRY[area.effect].pixel_effect is not None and not earlier
    out.append(replace(step, per_pixel=per_pixel))
    return out


# No area: one mark of value 0 (unmarked) over the whole image, so the result is a copy.
NO_AREA = Area.model_construct(shape="rect", rect=(0.0, 0.0, 1.0, 1.0), value=0, effect="identity")


def build(params: StencilParams, scene: SceneInfo) -> list[ScreenPass]:
    marks: list[ScreenPass] = []
    for i, area in enumerate(params.areas or [NO_AREA]):
        uniforms = {
            "u_rect": area.rect,
            "u_circle": area.circle,
            "u_water_level": area.level,
            "u_water_extent": 1.0e6,
            "u_mark_color": PALETTE[(area.value - 1) % len(PALETTE)] if area.value else (0, 0, 0),
            "u_value": float(area.value),
        }
        marks.append(
            ScreenPass(
                MASK,
                ProgramSpec(MARK_VERTEX, MARK, defines=(("SHAPE", str(SHAPES[area.shape])),)),
                # Only the object and the water read depth: a frame of rectangles and discs
                # needs no G-buffer pass (a whole mesh draw, most of the stencil path's cost).
                inputs={"u_gbuffer": GBUFFER} if area.shape in DEPTH_SHAPES else {},
                uniforms=uniforms,
                stencil=StencilUse(GROUP, area.value, "mark", clear=i == 0),
                scissor=area_box(area, scene.width, scene.height) if area.value else None,
            )
        )
    # The image under the effects: a blit of all of it (cheaper than a copy pass where the
    # stencil is 0; a blit ignores the stencil test), then each value's effect over its area.
    copy = image_pass(NAME, COPY, params.addressing, source=IMAGE, advances=False)
    earlier: list[ScreenPass] = []
    finals = [replace(copy, blit=True, stencil=StencilUse(GROUP, 0, "equal", clear=True))]
    for value, area in effects(params).items():
        box = union_box(
            [area_box(a, scene.width, scene.height) for a in params.areas if a.value == value]
        )
        *before, last = _effect_passes(value, area, params, scene, box)
        earlier += before
        finals.append(last)
    finals[-1] = replace(finals[-1], advances=True)
    return [*marks, *earlier, *finals]


register(
    Technique(
        name="stencil",
        kind="post",
        title="Stencil-selected effects",
        description=__doc__ or "",
        params=StencilParams,
        build=build,
        shader_files=(SCREEN_QUAD, MARK_VERTEX, MARK, COPY, RIPPLE, WAVE_LIB, SOURCE_LIB),
        targets=(MASK, NAME),
        target_list=target_names,
    )
)
