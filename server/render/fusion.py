"""Consecutive per-pixel post effects as one full-screen pass (pmndrs/postprocessing's
EffectPass): plain data, no GL.

A per-pixel effect reads only its own pixel of the image, so a chain of them (contrast, then
black & white, then sepia) needs to read and write the image only once. Such an effect is a
GLSL function of the colour and its arguments (``PixelEffect``: post/sepia.glsl's
``sepia_effect(c, amount, ceiling)``), which its own shader calls with its uniforms;
post/fused.frag includes the run's libraries and calls their functions in order, with every
argument packed in one ``vec4 u_p[]`` (one slot an argument), so a parameter change is a
uniform, never a recompile.
Between two effects the fused pass rounds the colour as the unfused chain's target would have
stored it (8-bit steps, half floats, nothing on rgba32f), so fused and unfused give the same
pixels.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

from .plan import IMAGE, ProgramSpec, ScreenPass, UniformValue

FUSED_FRAGMENT = "post/fused.frag"
ArgType = Literal["float", "int", "bool", "vec3"]
# post/fused.frag's QUANTIZE: 8-bit steps; half floats rounded to nearest, or toward zero.
QUANTIZE = {"f1": 1, "f4": 0}
HALF = {"nearest": 2, "zero": 3}


@dataclass(frozen=True)
class PixelEffect:
    """A post technique's effect as a function of one pixel: ``function(c, args...)`` in
    ``library``, its arguments the pass's uniforms named in ``arguments``, in order."""

    library: str
    function: str
    arguments: tuple[tuple[str, ArgType], ...]


def _slot(i: int, kind: ArgType) -> str:
    if kind == "vec3":
        return f"u_p[{i}].xyz"
    if kind == "int":
        return f"int(u_p[{i}].x)"
    if kind == "bool":
        return f"(u_p[{i}].x > 0.5)"
    return f"u_p[{i}].x"


def _packed(value: UniformValue) -> tuple[float, float, float, float]:
    if isinstance(value, (tuple, list)):
        v = [float(x) for x in value][:4]  # type: ignore[arg-type]
        return (*v, *([0.0] * (4 - len(v))))  # type: ignore[return-value]
    return (float(value), 0.0, 0.0, 0.0)  # type: ignore[arg-type]


def fuse(
    run: list[tuple[PixelEffect, ScreenPass]], dtype: str, half_rounding: str = "nearest"
) -> ScreenPass:
    """One pass doing ``run``'s effects in order on the image, named as the last of them (it
    writes what the last one wrote), reading the image as the first one does. ``dtype`` is
    the format the unfused passes would store between effects (the frame's), and
    ``half_rounding`` how the driver rounds when that is rgba16f."""
    calls, slots = [], []
    for k, (effect, step) in enumerate(run):
        args = []
        for name, kind in effect.arguments:
            args.append(_slot(len(slots), kind))
            slots.append(_packed(step.uniforms[name]))
        call = f"{effect.function}(c, {', '.join(args)})"
        # Rounded as a target between two effects stores; the last one's store rounds itself.
        calls.append(f"c = {call};" if k == len(run) - 1 else f"c = q({call});")
    first, last = run[0][1], run[-1][1]
    defines = dict(first.program.defines)  # the first one's addressing: all read one texel
    quantize = HALF[half_rounding] if dtype == "f2" else QUANTIZE[dtype]
    defines.update(FUSED_CHAIN=" ".join(calls), FUSED_SLOTS=str(len(slots)), QUANTIZE=str(quantize))
    libraries = tuple(dict.fromkeys(effect.library for effect, _ in run))
    program = ProgramSpec(
        first.program.vertex, FUSED_FRAGMENT, defines=tuple(defines.items()), libraries=libraries
    )
    return replace(
        last,
        program=program,
        inputs={"u_image": first.inputs.get("u_image", IMAGE)},
        uniforms={"u_p": slots},
        textures={},
        rect_inputs=first.rect_inputs,
        timer_name="+".join(step.name for _, step in run),
    )
