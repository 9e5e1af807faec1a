"""Cel shading, the whole family of the lecture, as one technique with modes.

- single: the material colour, no lighting at all;
- two_tone: lit above a threshold of n·l, shadow below; by a conditional in the shader (the
  lecture's way on shader hardware) or by a classic 1D texture lookup;
- three_tone: shadow, lit and highlight, by conditional or texture;
- lake_ramp: Lake et al. 2000: a 1D ramp that is half shadow, almost half lit and a one-texel
  highlight, NEAREST filtered and sampled at texel centres (linear filtering is offered only to
  show the trap: the highlight smears).

The tone input is ``max(0, n·l)`` of the key light (the first light), computed per vertex and
interpolated (the lecture's method) or per fragment.
"""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ...render.plan import MaterialPlan, ProgramSpec, TextureSpec, ramp_texture
from ...schema_types import Color, Float, Int, rgb
from ..base import SceneInfo, Technique
from ..registry import register
from ..schema_rules import active_when, bound, rules

if TYPE_CHECKING:  # imported where data is built, in the worker (techniques/__init__.py)
    import numpy as np

MODES = ("single", "two_tone", "three_tone", "lake_ramp")


# The Lake ramp's fields.
WHEN_LAKE_RAMP = active_when({"mode": "lake_ramp"})

# The two- and three-tone modes' fields.
WHEN_BANDED = active_when({"mode": ["two_tone", "three_tone"]})

# Every mode that lights (all but single).
WHEN_LIT = active_when({"mode": ["two_tone", "three_tone", "lake_ramp"]})


class CelParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    mode: Literal["single", "two_tone", "three_tone", "lake_ramp"] = Field(
        "two_tone", description="Which cel style: single tone, two tone, three tone or Lake ramp"
    )
    method: Literal["conditional", "texture"] = Field(
        "conditional",
        description="two/three tone: compare in the shader, or look up a 1D texture (classic)",
        json_schema_extra=WHEN_BANDED,
    )
    lighting: Literal["per_vertex", "per_fragment"] = Field(
        "per_vertex",
        description="n·l per vertex and interpolated (the lecture's method) or per fragment",
        json_schema_extra=WHEN_LIT,
    )
    lit_color: Color = Field("#f08c3c", description="Lit tone; the only colour in single mode")
    shadow_color: Color = Field(
        "#7a3a22",
        description="Shadow tone",
        json_schema_extra=WHEN_LIT,
    )
    highlight_color: Color = Field(
        "#fff4dc",
        description="Highlight tone (three tone, Lake)",
        json_schema_extra=active_when({"mode": ["three_tone", "lake_ramp"]}),
    )
    threshold: Float = Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="max(0, n·l) at or above this is lit, below is shadow",
        json_schema_extra=WHEN_BANDED,
    )
    highlight_threshold: Float = Field(
        0.95,
        ge=0.0,
        le=1.0,
        description="three tone: max(0, n·l) at or above this is highlight",
        json_schema_extra=rules(
            active_when({"mode": "three_tone"}),
            bound("minimum", "threshold", message="at or above threshold"),
        ),
    )
    texture_size: Int = Field(
        256,
        ge=2,
        le=4096,
        description="Width in texels of the two/three tone lookup texture",
        json_schema_extra=active_when({"mode": ["two_tone", "three_tone"], "method": "texture"}),
    )
    ramp_texels: Int = Field(
        16,
        ge=3,
        le=256,
        description="Lake ramp width: half shadow, the rest lit, top highlight",
        json_schema_extra=WHEN_LAKE_RAMP,
    )
    highlight_texels: Int = Field(
        1,
        ge=0,
        le=128,
        description="Lake ramp: texels of highlight at the top (usually one)",
        json_schema_extra=rules(
            active_when({"mode": "lake_ramp"}),
            # The model's check: highlight_texels <= ramp_texels - ramp_texels // 2 - 1.
            bound(
                "maximum",
                "ramp_texels",
                times=0.5,
                round="ceil",
                plus=-1,
                message="must leave at least one lit texel in the ramp (ramp texels)",
            ),
        ),
    )
    ramp_filter: Literal["nearest", "linear"] = Field(
        "nearest",
        description="Lake ramp filtering; linear smears the highlight (the known trap)",
        json_schema_extra=WHEN_LAKE_RAMP,
    )
    texel_centres: bool = Field(
        True,
        description="Lake ramp: snap lookups to texel centres (off shows edge bleeding)",
        json_schema_extra=WHEN_LAKE_RAMP,
    )

    @model_validator(mode="after")
    def _check(self) -> CelParams:
        if self.highlight_threshold < self.threshold:
            raise ValueError("highlight_threshold must be at or above threshold")
        if self.highlight_texels > self.ramp_texels - self.ramp_texels // 2 - 1:
            raise ValueError("highlight_texels must leave at least one lit texel in the ramp")
        return self


def tone_ramp(params: CelParams) -> np.ndarray:
    """The lookup texture's colours, (W, 3) in 0..1, for the texture methods and Lake."""
    import numpy as np

    lit, shadow, high = (
        np.array(rgb(c)) for c in (params.lit_color, params.shadow_color, params.highlight_color)
    )
    if params.mode == "lake_ramp":
        n = params.ramp_texels
        half = n // 2
        out = np.repeat(lit[None, :], n, axis=0)
        out[:half] = shadow
        if params.highlight_texels:
            out[n - params.highlight_texels :] = high
        return out
    n = params.texture_size
    centres = (np.arange(n) + 0.5) / n  # the n·l each texel stands for
    out = np.where((centres >= params.threshold)[:, None], lit, shadow)
    if params.mode == "three_tone":
        out = np.where((centres >= params.highlight_threshold)[:, None], high, out)
    return out


def _uses_texture(params: CelParams) -> bool:
    return params.mode == "lake_ramp" or (
        params.mode in ("two_tone", "three_tone") and params.method == "texture"
    )


@cache
def _unused_ramp() -> TextureSpec:
    """Bound when no lookup is needed, one texture whatever the parameters: a conditional-mode
    threshold never uploads one."""
    import numpy as np

    return TextureSpec(np.zeros((1, 1, 3), dtype=np.uint8))


def build(params: CelParams, scene: SceneInfo) -> MaterialPlan:
    if _uses_texture(params):
        filt = params.ramp_filter if params.mode == "lake_ramp" else "nearest"
        ramp = ramp_texture(tone_ramp(params), filter=filt)
        width = ramp.data.shape[1]
    else:
        ramp, width = _unused_ramp(), 1
    return MaterialPlan(
        program=ProgramSpec("scene/mesh.vert", "cel/cel.frag"),
        uniforms={
            "u_mode": MODES.index(params.mode),
            "u_use_texture": _uses_texture(params),
            "u_per_vertex": params.lighting == "per_vertex",
            "u_lit_color": rgb(params.lit_color),
            "u_shadow_color": rgb(params.shadow_color),
            "u_highlight_color": rgb(params.highlight_color),
            "u_threshold": params.threshold,
            "u_highlight_threshold": params.highlight_threshold,
            "u_ramp_width": float(width),
            "u_texel_centres": params.texel_centres or params.mode != "lake_ramp",
        },
        textures={"u_ramp": ramp},
    )


register(
    Technique(
        name="cel",
        kind="material",
        title="Cel shading",
        description=__doc__ or "",
        params=CelParams,
        build=build,
        shader_files=("scene/mesh.vert", "cel/cel.frag"),
    )
)
