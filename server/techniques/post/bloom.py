"""Bloom: light above a threshold spreads into its surroundings. Three steps, four passes:

(1) bright pass ``bloom.bright``: b = c · max(L − threshold, 0) / L, L = the Rec. 709
    luminance of c (what exceeds the threshold, hue kept; 0 where L ≤ threshold);
(2) a separable Gaussian blur of b (the blur technique's passes: ``bloom.horizontal``, then
    ``bloom.blur``; weights exp(−x²/(2σ²)) normalised, σ defaults to radius / 2);
(3) add ``bloom``: out = c + intensity · blur(b).

Every intermediate is a float target; so is the result when the scene is HDR (the preset's
``hdr``), so that a tone mapping after it sees the added light above 1. Full resolution, radius
at most 16 texels (no downsampled chain). Shaders: post/bloom_bright.frag, post/blur.frag,
post/bloom_add.frag.
"""

from __future__ import annotations

from dataclasses import replace

from pydantic import BaseModel, ConfigDict, Field

from ...render.plan import SceneInfo, ScreenPass
from ...schema_types import Float, Int
from ..base import Technique
from ..registry import register
from .blur import FRAGMENT as BLUR
from .blur import MAX_RADIUS, TAPS_LIB, BlurParams
from .blur import build as build_blur
from .common import SCREEN_QUAD, SOURCE_LIB, Addressing, addressing_field, image_pass
from .tone_mapping import LUMINANCE

BRIGHT = "post/bloom_bright.frag"
ADD = "post/bloom_add.frag"


class BloomParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    threshold: Float = Field(
        1.0, ge=0.0, le=1000.0, description="Luminance above which light blooms (1: HDR only)"
    )
    radius: Int = Field(8, ge=1, le=MAX_RADIUS, description="Blur radius in texels")
    sigma: Float | None = Field(
        None, gt=0.0, le=64.0, description="Gaussian standard deviation (default radius / 2)"
    )
    intensity: Float = Field(1.0, ge=0.0, le=100.0, description="How much blurred light is added")
    addressing: Addressing = addressing_field()


def build(params: BloomParams, scene: SceneInfo) -> list[ScreenPass]:
    a = params.addressing
    bright = image_pass(
        "bloom.bright",
        BRIGHT,
        a,
        uniforms={"u_threshold": params.threshold, "u_luminance": LUMINANCE},
        dtype="f4",
        advances=False,
    )
    blur = BlurParams(kernel="gaussian", radius=params.radius, sigma=params.sigma, addressing=a)
    horizontal, vertical = build_blur(blur, scene)
    horizontal = replace(
        horizontal, name="bloom.horizontal", inputs={**horizontal.inputs, "u_image": bright.name}
    )
    vertical = replace(
        vertical,
        name="bloom.blur",
        inputs={**vertical.inputs, "u_image": horizontal.name},
        dtype="f4",
        advances=False,
    )
    add = image_pass(
        "bloom",
        ADD,
        a,
        inputs={"u_bloom": vertical.name},
        uniforms={"u_intensity": params.intensity},
        dtype="f4" if scene.hdr else "f1",
    )
    return [bright, horizontal, vertical, add]


register(
    Technique(
        name="bloom",
        kind="post",
        title="Bloom (bright pass, separable Gaussian, add)",
        description=__doc__ or "",
        params=BloomParams,
        build=build,
        shader_files=(SCREEN_QUAD, BRIGHT, BLUR, TAPS_LIB, ADD, SOURCE_LIB),
        targets=("bloom.bright", "bloom.horizontal", "bloom.blur", "bloom"),
    )
)
