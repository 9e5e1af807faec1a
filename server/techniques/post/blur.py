"""Blur, box or Gaussian, of a given radius r (a kernel 2r + 1 texels wide), in two forms with
the same result: separable (a horizontal pass into a float target, then a vertical one, 2·(2r+1)
taps a pixel) or a single pass over the (2r+1)² square (weights w[dx]·w[dy]).

Weights: box 1/(2r+1); Gaussian exp(-x²/(2σ²)) for x in -r..r, normalised to sum 1 (σ defaults
to r/2). Borders clamp to the edge texel. The neighbours' coordinates are found three ways with
identical pixels: computed in the fragment shader, precomputed in the vertex shader into
varyings (as many as GL_MAX_VARYING_COMPONENTS allows: 2·(components/4 − 1) taps, one vec4
kept for the pixel, 62 of them on llvmpipe's 128 components; taps beyond are computed), or
textureOffset with compile-time offsets (r ≤ 7: the smallest GL_MAX_PROGRAM_TEXEL_OFFSET).
Shaders: post/blur.frag, post/blur_taps.glsl, post/blur_taps.vert.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator

from ...render.plan import IMAGE, SceneInfo, ScreenPass
from ...schema_types import Float, Int
from ..base import Technique
from ..registry import register
from ..schema_rules import active_when
from .common import SCREEN_QUAD, SOURCE_LIB, Addressing, addressing_field, image_pass

if TYPE_CHECKING:  # imported where data is built, in the worker (techniques/__init__.py)
    import numpy as np

FRAGMENT = "post/blur.frag"
TAPS_LIB = "post/blur_taps.glsl"
TAPS_VERTEX = "post/blur_taps.vert"
MAX_RADIUS = 16
MAX_OFFSET_RADIUS = 7  # GL guarantees textureOffset offsets in -8..7
NEIGHBOURS = {"fragment": 0, "varyings": 1, "texture_offset": 2}


class BlurParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    kernel: Literal["box", "gaussian"] = Field("gaussian", description="Box or Gaussian weights")
    form: Literal["separable", "single_pass"] = Field(
        "separable",
        description="separable: a horizontal then a vertical pass; single_pass: the whole square",
    )
    neighbours: Literal["fragment", "varyings", "texture_offset"] = Field(
        "fragment",
        description="How the neighbours' coordinates are found: computed in the fragment "
        "shader, precomputed in the vertex shader into varyings, or textureOffset with "
        "compile-time offsets (radius at most 7)",
    )
    addressing: Addressing = addressing_field()
    radius: Int = Field(3, ge=1, le=MAX_RADIUS, description="Kernel radius r in texels (2r+1 wide)")
    sigma: Float | None = Field(
        None,
        gt=0.0,
        le=64.0,
        description="Gaussian standard deviation in texels (default r/2)",
        json_schema_extra=active_when({"kernel": "gaussian"}),
    )

    @field_validator("radius")
    @classmethod
    def _offset_reach(cls, v: int, info: ValidationInfo) -> int:
        if info.data.get("neighbours") == "texture_offset" and v > MAX_OFFSET_RADIUS:
            raise ValueError(
                f"textureOffset reaches at most {MAX_OFFSET_RADIUS} texels: radius must be "
                f"<= {MAX_OFFSET_RADIUS} with neighbours 'texture_offset'"
            )
        return v


def weights(kernel: str, radius: int, sigma: float | None = None) -> np.ndarray:
    """The 1D weights for offsets -r..r, summing to 1."""
    import numpy as np

    x = np.arange(-radius, radius + 1, dtype=np.float64)
    if kernel == "box":
        w = np.ones_like(x)
    else:
        s = sigma if sigma is not None else radius / 2.0
        w = np.exp(-(x * x) / (2.0 * s * s))
    return w / w.sum()


def tap_list(radius: int, axis: int) -> str:
    """TAP(k, dx, dy) for every tap with literal offsets, in blur_taps.glsl's order."""
    d = 2 * radius + 1
    if axis == 2:
        taps = [(k, k % d - radius, k // d - radius) for k in range(d * d)]
    else:
        taps = [(k, k - radius, 0) if axis == 0 else (k, 0, k - radius) for k in range(d)]
    return " ".join(f"TAP({k}, {dx}, {dy})" for k, dx, dy in taps)


def _pass(name: str, source: str, axis: int, params: BlurParams, last: bool) -> ScreenPass:
    defines: dict[str, object] = {
        "RADIUS": params.radius,
        "AXIS": axis,
        "NEIGHBOURS": NEIGHBOURS[params.neighbours],
    }
    if params.neighbours == "texture_offset":
        defines["TAP_LIST"] = tap_list(params.radius, axis)
    w = [float(v) for v in weights(params.kernel, params.radius, params.sigma)]
    return image_pass(
        name,
        FRAGMENT,
        params.addressing,
        source=source,
        vertex=TAPS_VERTEX if params.neighbours == "varyings" else SCREEN_QUAD,
        uniforms={"u_weights": w},
        defines=defines,
        dtype="f1" if last else "f4",
        advances=last,
    )


def build(params: BlurParams, scene: SceneInfo) -> list[ScreenPass]:
    if params.form == "single_pass":
        return [_pass("blur", IMAGE, 2, params, last=True)]
    return [
        _pass("blur.horizontal", IMAGE, 0, params, last=False),
        _pass("blur", "blur.horizontal", 1, params, last=True),
    ]


register(
    Technique(
        name="blur",
        kind="post",
        title="Blur (box or Gaussian, separable or single pass)",
        description=__doc__ or "",
        params=BlurParams,
        build=build,
        shader_files=(SCREEN_QUAD, TAPS_VERTEX, FRAGMENT, TAPS_LIB, SOURCE_LIB),
        targets=("blur.horizontal", "blur"),
        target_when={"blur.horizontal": {"form": ("separable",)}},
    )
)
