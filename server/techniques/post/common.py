"""What every post technique shares: the lecture's full-screen pass (post/screen_quad.vert,
pixel coordinates and the slide's projection), the addressing switch for its input, a helper
that makes one ScreenPass reading the image so far, and the declaration of a per-pixel effect
(``per_pixel_effect``: its parameter model and one GLSL function make the whole technique)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Literal

from pydantic import BaseModel, Field

from ...render.fusion import ArgType, PixelEffect
from ...render.plan import IMAGE, ProgramSpec, SceneInfo, ScreenPass, UniformValue
from ..base import Technique

SCREEN_QUAD = "post/screen_quad.vert"
SOURCE_LIB = "post/source.glsl"
EFFECT_FRAGMENT = "post/effect.frag"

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
    libraries: tuple[str, ...] = (),
) -> ScreenPass:
    """A full-screen pass of ``fragment`` reading ``source`` as u_image (post/source.glsl)."""
    all_defines = {"ADDRESSING": ADDRESSING_DEFINE[addressing], **(defines or {})}
    return ScreenPass(
        name,
        ProgramSpec(
            vertex,
            fragment,
            defines=tuple((k, str(v)) for k, v in all_defines.items()),
            libraries=libraries,
        ),
        inputs={"u_image": source, **(inputs or {})},
        uniforms=dict(uniforms or {}),
        dtype=dtype,
        advances=advances,
        rect_inputs=("u_image",) if addressing == "rectangle" else (),
    )


def per_pixel_effect(
    name: str,
    *,
    title: str,
    description: str,
    params: type[BaseModel],
    function: str,
    arguments: Sequence[tuple[str, ArgType]],
    uniforms: Callable[[Any, SceneInfo], dict[str, UniformValue]],
    library: str | None = None,
    fragment: str | None = None,
) -> Technique:
    """A per-pixel post effect, declared once: ``params`` (with an ``addressing`` field) and
    ``function(c, args...)`` in ``library`` (post/NAME.glsl unless named), its arguments the
    uniforms ``uniforms(params, scene)`` gives, in the order of ``arguments`` (name, GLSL type).

    Everything else comes from the declaration: the full-screen pass (``fragment``, a stage of
    the effect's own calling the function; without one post/effect.frag, which declares the
    uniforms and calls the function from defines), the effect's slot in a fused chain
    (render/fusion.py includes the library), its use as a stencil area's effect (any post
    technique) and its entry in GET /api/techniques and the preset schema."""
    library = library or f"post/{name}.glsl"
    effect = PixelEffect(library, function, tuple(arguments))
    if fragment is None:
        declared = " ".join(f"uniform {kind} {uniform};" for uniform, kind in effect.arguments)
        call = f"{function}(source_at(v_pixel), {', '.join(u for u, _ in effect.arguments)})"
        defines: dict[str, object] = {"EFFECT_UNIFORMS": declared, "EFFECT_CALL": call}
        stage, libraries = EFFECT_FRAGMENT, (library,)
    else:
        defines, stage, libraries = {}, fragment, ()

    def build(p: Any, scene: SceneInfo) -> list[ScreenPass]:
        values = uniforms(p, scene)
        return [
            image_pass(
                name, stage, p.addressing, uniforms=values, defines=defines, libraries=libraries
            )
        ]

    return Technique(
        name=name,
        kind="post",
        title=title,
        description=description,
        params=params,
        build=build,
        shader_files=(SCREEN_QUAD, stage, library, SOURCE_LIB),
        pixel_effect=effect,
        targets=(name,),
    )
