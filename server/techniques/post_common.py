"""What every post technique shares: the lecture's full-screen pass (post/screen_quad.vert,
pixel coordinates and the slide's projection), the addressing switch for its input, and a
helper that makes one ScreenPass reading the image so far."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from ..render.plan import IMAGE, ProgramSpec, SceneInfo, ScreenPass, UniformValue

SCREEN_QUAD = "post/screen_quad.vert"
SOURCE_LIB = "post/source.glsl"

Addressing = Literal["rectangle", "texel_fetch", "normalized"]
ADDRESSING_DEFINE: dict[str, int] = {"rectangle": 0, "texel_fetch": 1, "normalized": 2}


def addressing_field() -> Addressing:
    return Field(
        "texel_fetch",
        description="How the input image is read: 'rectangle' a real GL_TEXTURE_RECTANGLE "
        "through sampler2DRect at pixel coordinates, 'texel_fetch' texelFetch on a 2D texture, "
        "'normalized' texture() on a 2D texture at pixel / size; identical pixels",
    )


def amount_field() -> float:
    return Field(1.0, ge=0.0, le=1.0, description="Mix from the input (0) to the full effect (1)")


# The ceiling of an effect's clamp: 1 on an 8-bit frame; on an HDR frame none (a float's
# largest finite value), so values over 1 survive until a tone mapper maps them.
HDR_CEILING = 3.0e38


def ceiling(scene: SceneInfo) -> float:
    return HDR_CEILING if scene.hdr else 1.0


def image_pass(
    name: str,
    fragment: str,
    addressing: Addressing,
    *,
    source: str = IMAGE,
    vertex: str = SCREEN_QUAD,
    uniforms: dict[str, UniformValue] | None = None,
    defines: dict[str, object] | None = None,
    inputs: dict[str, str] | None = None,
    dtype: Literal["f1", "f4"] = "f1",
    advances: bool = True,
) -> ScreenPass:
    """A full-screen pass of ``fragment`` reading ``source`` as u_image (post/source.glsl)."""
    all_defines = {"ADDRESSING": ADDRESSING_DEFINE[addressing], **(defines or {})}
    return ScreenPass(
        name,
        ProgramSpec(vertex, fragment, defines=tuple((k, str(v)) for k, v in all_defines.items())),
        inputs={"u_image": source, **(inputs or {})},
        uniforms=dict(uniforms or {}),
        dtype=dtype,
        advances=advances,
        rect_inputs=("u_image",) if addressing == "rectangle" else (),
    )
