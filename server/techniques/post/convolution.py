"""General convolution with a user kernel K, square and odd (n x n, n = 2r + 1, at most
15 x 15), laid over the image as written (row 0 is the image's top row):

    out(x, y) = bias + Σ_{i,j} K[i][j] · in(x + j − r, y + i − r)      (y down, as K is written)

which is the correlation form that GIMP's and most shader "convolution" filters compute;
``flip`` turns K by 180° first, the convolution of the textbook (the same for a symmetric K).
``normalise`` divides K by its sum (a blur stays as bright; refused for a kernel summing to 0,
such as an edge detector). Borders clamp to the edge texel. One full-screen pass, n² taps
(shaders/post/convolve.frag).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator

from ...render.plan import SceneInfo, ScreenPass
from ...schema_types import Float
from ..base import Technique
from ..registry import register
from .common import SCREEN_QUAD, SOURCE_LIB, Addressing, addressing_field, image_pass

if TYPE_CHECKING:  # imported where data is built, in the worker (techniques/__init__.py)
    import numpy as np

FRAGMENT = "post/convolve.frag"
MAX_SIZE = 15
SHARPEN = [[0.0, -1.0, 0.0], [-1.0, 5.0, -1.0], [0.0, -1.0, 0.0]]


class ConvolutionParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    normalise: bool = Field(False, description="Divide the kernel by its sum (sum must not be 0)")
    kernel: list[list[Float]] = Field(
        default_factory=lambda: [row[:] for row in SHARPEN],
        description=f"The kernel as rows, top row first: n x n with n odd, at most {MAX_SIZE}",
    )
    flip: bool = Field(
        False, description="Turn the kernel by 180° first: true convolution, not correlation"
    )
    bias: Float = Field(0.0, ge=-1.0, le=1.0, description="Added after the sum (0.5 for emboss)")
    addressing: Addressing = addressing_field()

    @field_validator("kernel")
    @classmethod
    def _square_and_odd(cls, k: list[list[float]], info: ValidationInfo) -> list[list[float]]:
        n = len(k)
        if n == 0 or any(len(row) != n for row in k):
            sizes = ", ".join(str(len(row)) for row in k[: MAX_SIZE + 1]) or "none"
            raise ValueError(f"the kernel must be square: {n} rows of lengths {sizes}")
        if n % 2 == 0:
            raise ValueError(f"the kernel must have an odd size (a centre texel), got {n} x {n}")
        if n > MAX_SIZE:
            raise ValueError(f"the kernel is at most {MAX_SIZE} x {MAX_SIZE}, got {n} x {n}")
        if not all(math.isfinite(v) for row in k for v in row):
            raise ValueError("the kernel's values must be finite")
        if info.data.get("normalise") and abs(sum(map(sum, k))) < 1e-9:
            raise ValueError("normalise needs a kernel whose sum is not 0 (this one sums to 0)")
        return k


def effective_kernel(params: ConvolutionParams) -> np.ndarray:
    """K as the shader applies it: flipped and normalised as asked, row 0 the top row."""
    import numpy as np

    k = np.asarray(params.kernel, dtype=np.float64)
    if params.flip:
        k = k[::-1, ::-1]
    if params.normalise:
        k = k / k.sum()
    return k


def build(params: ConvolutionParams, scene: SceneInfo) -> list[ScreenPass]:
    k = effective_kernel(params)
    return [
        image_pass(
            "convolution",
            FRAGMENT,
            params.addressing,
            uniforms={"u_kernel": [float(v) for v in k.ravel()], "u_bias": params.bias},
            defines={"SIZE": len(k)},
            dtype="f4" if scene.hdr else "f1",
        )
    ]


register(
    Technique(
        name="convolution",
        kind="post",
        title="Convolution (user kernel)",
        description=__doc__ or "",
        params=ConvolutionParams,
        build=build,
        shader_files=(SCREEN_QUAD, FRAGMENT, SOURCE_LIB),
        targets=("convolution",),
    )
)
