"""Gooch technical illustration shading (Gooch, Gooch, Shirley, Cohen 1998): warm to cool
instead of light to dark.

    k_cool = (0, 0, b) + α k_d        k_warm = (y, y, 0) + β k_d
    t = (1 + n·l) / 2                 colour = t k_warm + (1 - t) k_cool

so the side facing the key light (the first light) is warm and the side facing away is cool
(the transcription that swaps them is wrong). Following the lecture, t comes from n·l computed per
vertex and interpolated (or per fragment), and the colour is looked up per fragment in a 1D
blue-green to yellow-orange gradient texture built from b, y, α, β and k_d (each channel clamped
to 0..1), or from user gradient stops (position 0 is the cool end, t = 0). Defaults b = 0.55,
y = 0.3, α = 0.25, β = 0.5 are those of the widely used RenderMan Gooch shader (the paper's own
figure values vary). The light's colour does not enter: the tone is the warm-cool blend.

An optional Phong-style highlight adds ``strength c_0 max(0, r·v)^exponent`` (r = reflect(-l,
n), c_0 the key light's colour), per fragment. The paper's black silhouettes and white creases
are edge passes, added by presets.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import MaterialPlan, ProgramSpec, TextureSpec, ramp_texture
from ...schema_types import Color, Float, Int, rgb
from ..base import SceneInfo, Technique
from ..registry import register
from ..schema_rules import active_when
from .ramps import (
    GradientStop,
    GradientStops,
    ramp_texel_positions,
    stops_from_pairs,
    stops_texture,
)

if TYPE_CHECKING:  # imported where data is built, in the worker (techniques/__init__.py)
    import numpy as np


def _default_stops() -> list[GradientStop]:
    # Blue-green (cool, t = 0) to yellow-orange (warm, t = 1), the lecture's description.
    return stops_from_pairs([(0.0, "#1f6f8b"), (0.5, "#8fb39a"), (1.0, "#f2a93b")])


# The formula's fields: user gradient stops replace them.
WHEN_FORMULA = active_when({"gradient": "formula"})

# The highlight's fields: while it is on.
WHEN_HIGHLIGHT = active_when({"highlight": True})


class GoochParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    k_d: Color = Field(
        "#cccccc",
        description="k_d, the object's diffuse colour",
        json_schema_extra=WHEN_FORMULA,
    )
    b: Float = Field(
        0.55,
        ge=0.0,
        le=1.0,
        description="b, blue of k_cool = (0, 0, b) + α k_d",
        json_schema_extra=WHEN_FORMULA,
    )
    y: Float = Field(
        0.3,
        ge=0.0,
        le=1.0,
        description="y, yellow of k_warm = (y, y, 0) + β k_d",
        json_schema_extra=WHEN_FORMULA,
    )
    alpha: Float = Field(
        0.25,
        ge=0.0,
        le=1.0,
        description="α, share of k_d in k_cool",
        json_schema_extra=WHEN_FORMULA,
    )
    beta: Float = Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="β, share of k_d in k_warm",
        json_schema_extra=WHEN_FORMULA,
    )
    gradient: Literal["formula", "stops"] = Field(
        "formula",
        description="Build the gradient from b, y, α, β, k_d (t k_warm + (1 - t) k_cool), "
        "or from 'stops'",
    )
    stops: GradientStops = Field(
        default_factory=_default_stops,
        description="gradient 'stops': colours along t = (1 + n·l)/2, 0 cool (away from the "
        "light) to 1 warm (toward it)",
        json_schema_extra=active_when({"gradient": "stops"}),
    )
    texture_size: Int = Field(256, ge=2, le=4096, description="Gradient texture width")
    filter: Literal["nearest", "linear"] = Field(
        "linear",
        description="Gradient filtering: linear gives the smooth blend, nearest shows the texels",
    )
    lighting: Literal["per_vertex", "per_fragment"] = Field(
        "per_vertex",
        description="n·l per vertex and interpolated (the lecture's method) or per fragment; "
        "t = (1 + n·l)/2",
    )
    highlight: bool = Field(False, description="Add a Phong-style highlight")
    highlight_exponent: Float = Field(
        32.0,
        ge=1.0,
        le=512.0,
        description="Highlight exponent in max(0, r·v)^exponent",
        json_schema_extra=WHEN_HIGHLIGHT,
    )
    highlight_strength: Float = Field(
        0.6,
        ge=0.0,
        le=2.0,
        description="Highlight strength (times the key light's colour)",
        json_schema_extra=WHEN_HIGHLIGHT,
    )


def cool_warm(params: GoochParams) -> tuple[np.ndarray, np.ndarray]:
    import numpy as np

    kd = np.array(rgb(params.k_d))
    cool = np.array([0.0, 0.0, params.b]) + params.alpha * kd
    warm = np.array([params.y, params.y, 0.0]) + params.beta * kd
    return cool, warm


def gradient_texture(params: GoochParams) -> TextureSpec:
    import numpy as np

    width, filt = params.texture_size, params.filter
    if params.gradient == "stops":
        return stops_texture(params.stops, width, filt)
    cool, warm = cool_warm(params)
    t = ramp_texel_positions(width, filt)[:, None]
    return ramp_texture(np.clip(t * warm + (1.0 - t) * cool, 0.0, 1.0), filter=filt)


def build(params: GoochParams, scene: SceneInfo) -> MaterialPlan:
    return MaterialPlan(
        program=ProgramSpec("scene/mesh.vert", "gooch/gooch.frag"),
        uniforms={
            "u_per_vertex": params.lighting == "per_vertex",
            "u_gradient_width": float(params.texture_size),
            "u_gradient_linear": params.filter == "linear",
            "u_highlight": params.highlight,
            "u_highlight_exponent": params.highlight_exponent,
            "u_highlight_strength": params.highlight_strength,
        },
        textures={"u_gradient": gradient_texture(params)},
    )


register(
    Technique(
        name="gooch",
        kind="material",
        title="Gooch warm-to-cool shading",
        description=__doc__ or "",
        params=GoochParams,
        build=build,
        shader_files=("scene/mesh.vert", "gooch/gooch.frag"),
    )
)
