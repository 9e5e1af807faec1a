"""Team Fortress 2 illustrative shading (Mitchell, Francke, Eng 2007), the full equation:

    k_d [ a(n) + Σ_i c_i w((α (n·l_i) + β)^γ) ]
      + Σ_i [ k_s c_i max( f_s (v·r_i)^k_spec , f_r k_r (v·r_i)^k_rim ) ]
      + (n·u) f_r k_r a(v)

- k_d diffuse albedo; c_i the scene's light colours (up to four lights), l_i toward light i;
- a(d): the ambient cube, six colours weighted by the squared components of the unit vector d
  (Source SDK form): ``d.x² C[d.x<0 ? -x : +x] + d.y² C[±y] + d.z² C[±z]``; a(n) with the
  normal, a(v) with the view vector (toward the eye);
- w: the diffuse warp, a 1D ramp (built-in by name or user gradient stops) applied to the
  modified Lambert term; ``α n·l + β`` is clamped at 0 before the power γ, and the result is
  clamped to the ramp's domain 0..1. α = β = 0.5, γ = 1 is the commonly quoted TF2 setting
  (do not confuse with Half-Life 2's half Lambert, which squares: γ = 2);
- r_i = reflect(-l_i, n); ``v·r_i`` is clamped at 0 before its powers;
- k_s specular colour (mask), f_s the artist-tuned Fresnel factor of the ordinary specular and
  k_spec its exponent: constants here (the mesh format has no texture coordinates to map a
  mask or exponent texture with);
- f_r = (1 - n·v)^4 the rim Fresnel (n·v clamped to 0..1), k_r the rim mask (a constant), k_rim
  the broad rim exponent;
- u the world up vector; ``n·u`` is clamped at 0 so that the last term lights rims from above.

Every term has a switch, and ``debug`` shows one term alone (as it enters the sum, e.g. the
ambient view is k_d a(n)) whatever the switches say. Everything is per fragment; the colour is
multiplied by the scene's material tint and clamped by the 8-bit target.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import MaterialPlan, ProgramSpec
from ...schema_types import Color, Direction, Float, Int, rgb
from ..base import SceneInfo, Technique
from ..registry import register
from ..schema_rules import active_when
from .ramps import WARP_RAMPS, GradientStop, GradientStops, WarpName, stops_texture

# A nested Literal flattens into one (not a union of two), so an unknown name is one error
# that lists every choice.
WarpChoice = Literal[WarpName, "stops"]

DEBUG_VIEWS = ("off", "ambient", "diffuse_warp", "specular", "rim", "up_rim")


# The diffuse warp's fields: they matter while the diffuse term is drawn or shown alone.
WHEN_WARPED = active_when({"debug": "off", "diffuse_term": True}, {"debug": "diffuse_warp"})

# The terms' switches: they matter in the shaded view, not in a debug view.
WHEN_SHADED = active_when({"debug": "off"})

# The specular's fields: while the specular term is drawn or shown alone.
WHEN_SPECULAR = active_when({"debug": "off", "specular_term": True}, {"debug": "specular"})


class AmbientCube(BaseModel):
    """The six colours of the directional ambient term a(d), by the axis they face."""

    model_config = ConfigDict(extra="forbid")

    pos_x: Color = Field("#2a2a30", description="Ambient from +X")
    neg_x: Color = Field("#2a2a30", description="Ambient from -X")
    pos_y: Color = Field("#4a5470", description="Ambient from above (+Y), the sky")
    neg_y: Color = Field("#221c1a", description="Ambient from below (-Y), the ground bounce")
    pos_z: Color = Field("#303038", description="Ambient from +Z")
    neg_z: Color = Field("#2a2a30", description="Ambient from -Z")

    def colors(self) -> list[tuple[float, float, float]]:
        """In the shader's order: +x, -x, +y, -y, +z, -z."""
        return [
            rgb(c) for c in (self.pos_x, self.neg_x, self.pos_y, self.neg_y, self.pos_z, self.neg_z)
        ]


def _default_warp_stops() -> list[GradientStop]:
    return [s.model_copy() for s in WARP_RAMPS["tf2_warm"]]


class Tf2Params(BaseModel):
    model_config = ConfigDict(extra="forbid")

    k_d: Color = Field(
        "#b8583a",
        description="k_d, the diffuse albedo",
        json_schema_extra=active_when(
            {"debug": "off", "ambient_term": True},
            {"debug": "off", "diffuse_term": True},
            {"debug": ["ambient", "diffuse_warp"]},
        ),
    )
    ambient: AmbientCube = Field(
        default_factory=AmbientCube,
        description="a(n), a(v): the ambient cube's six colours",
        json_schema_extra=active_when(
            {"debug": "off", "ambient_term": True},
            {"debug": "off", "up_rim_term": True},
            {"debug": ["ambient", "up_rim"]},
        ),
    )
    warp_ramp: WarpChoice = Field(
        "tf2_warm",
        description="The diffuse warp w: a built-in ramp by name (tf2_warm, tf2_cool, linear "
        "= identity, two_band, three_band) or 'stops' for warp_stops",
        json_schema_extra=WHEN_WARPED,
    )
    warp_stops: GradientStops = Field(
        default_factory=_default_warp_stops,
        description="warp_ramp 'stops': the ramp w(x) for x = (α n·l + β)^γ in 0..1",
        json_schema_extra=active_when(
            {"warp_ramp": "stops", "debug": "off", "diffuse_term": True},
            {"warp_ramp": "stops", "debug": "diffuse_warp"},
        ),
    )
    warp_filter: Literal["nearest", "linear"] = Field(
        "linear",
        description="Warp ramp filtering: linear for painted ramps, nearest for bands",
        json_schema_extra=WHEN_WARPED,
    )
    warp_size: Int = Field(
        256,
        ge=2,
        le=4096,
        description="Warp ramp width in texels",
        json_schema_extra=WHEN_WARPED,
    )
    alpha: Float = Field(
        0.5,
        ge=0.0,
        le=4.0,
        description="α, scale of n·l in (α n·l + β)^γ",
        json_schema_extra=WHEN_WARPED,
    )
    beta: Float = Field(
        0.5,
        ge=-2.0,
        le=2.0,
        description="β, offset in (α n·l + β)^γ",
        json_schema_extra=WHEN_WARPED,
    )
    gamma: Float = Field(
        1.0,
        gt=0.0,
        le=8.0,
        description="γ, the power of (α n·l + β), clamped at 0 first",
        json_schema_extra=WHEN_WARPED,
    )
    k_s: Color = Field(
        "#ffffff",
        description="k_s, the specular colour (mask), a constant",
        json_schema_extra=active_when(
            {"debug": "off", "specular_term": True},
            {"debug": "off", "rim_term": True},
            {"debug": ["specular", "rim"]},
        ),
    )
    f_s: Float = Field(
        0.6,
        ge=0.0,
        le=4.0,
        description="f_s, the artist-tuned Fresnel factor of the specular",
        json_schema_extra=WHEN_SPECULAR,
    )
    k_spec: Float = Field(
        24.0,
        ge=1.0,
        le=512.0,
        description="k_spec, the specular exponent, a constant",
        json_schema_extra=WHEN_SPECULAR,
    )
    k_r: Float = Field(
        1.0,
        ge=0.0,
        le=4.0,
        description="k_r, the rim mask, a constant",
        json_schema_extra=active_when(
            {"debug": "off", "rim_term": True},
            {"debug": "off", "up_rim_term": True},
            {"debug": ["rim", "up_rim"]},
        ),
    )
    k_rim: Float = Field(
        2.0,
        gt=0.0,
        le=64.0,
        description="k_rim, the rim exponent (small: broad rims)",
        json_schema_extra=active_when({"debug": "off", "rim_term": True}, {"debug": "rim"}),
    )
    up: Direction = Field(
        (0.0, 1.0, 0.0),
        description="u, world up for the (n·u) f_r k_r a(v) term (normalised)",
        json_schema_extra=active_when({"debug": "off", "up_rim_term": True}, {"debug": "up_rim"}),
    )
    ambient_term: bool = Field(True, description="Include k_d a(n)", json_schema_extra=WHEN_SHADED)
    diffuse_term: bool = Field(
        True,
        description="Include k_d Σ c_i w((α n·l_i + β)^γ)",
        json_schema_extra=WHEN_SHADED,
    )
    specular_term: bool = Field(
        True,
        description="Include f_s (v·r_i)^k_spec in the max()",
        json_schema_extra=WHEN_SHADED,
    )
    rim_term: bool = Field(
        True,
        description="Include f_r k_r (v·r_i)^k_rim in the max()",
        json_schema_extra=WHEN_SHADED,
    )
    up_rim_term: bool = Field(
        True,
        description="Include (n·u) f_r k_r a(v)",
        json_schema_extra=WHEN_SHADED,
    )
    debug: Literal["off", "ambient", "diffuse_warp", "specular", "rim", "up_rim"] = Field(
        "off",
        description="Show one term alone, whatever the switches: ambient k_d a(n); diffuse_warp "
        "k_d Σ c_i w(...); specular Σ k_s c_i f_s (v·r_i)^k_spec; rim "
        "Σ k_s c_i f_r k_r (v·r_i)^k_rim; up_rim (n·u) f_r k_r a(v)",
    )


def warp_stops(params: Tf2Params) -> list[GradientStop]:
    return params.warp_stops if params.warp_ramp == "stops" else WARP_RAMPS[params.warp_ramp]


def build(params: Tf2Params, scene: SceneInfo) -> MaterialPlan:
    warp = stops_texture(warp_stops(params), params.warp_size, params.warp_filter)
    norm = sum(c * c for c in params.up) ** 0.5
    return MaterialPlan(
        program=ProgramSpec("scene/mesh.vert", "tf2/tf2.frag"),
        uniforms={
            "u_kd": rgb(params.k_d),
            "u_ambient_cube": params.ambient.colors(),
            "u_alpha": params.alpha,
            "u_beta": params.beta,
            "u_gamma": params.gamma,
            "u_ks": rgb(params.k_s),
            "u_fs": params.f_s,
            "u_kspec": params.k_spec,
            "u_kr": params.k_r,
            "u_krim": params.k_rim,
            "u_up": tuple(c / norm for c in params.up),
            "u_ambient_term": params.ambient_term,
            "u_diffuse_term": params.diffuse_term,
            "u_specular_term": params.specular_term,
            "u_rim_term": params.rim_term,
            "u_up_rim_term": params.up_rim_term,
            "u_debug": DEBUG_VIEWS.index(params.debug),
            "u_warp_width": float(params.warp_size),
            "u_warp_linear": params.warp_filter == "linear",
        },
        textures={"u_warp": warp},
    )


register(
    Technique(
        name="tf2",
        kind="material",
        title="Team Fortress 2 illustrative shading",
        description=__doc__ or "",
        params=Tf2Params,
        build=build,
        shader_files=("scene/mesh.vert", "tf2/tf2.frag", "lib/ambient_cube.glsl"),
    )
)
