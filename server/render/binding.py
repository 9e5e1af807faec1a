"""Every active uniform of a program, set for every draw.

A cached program keeps whatever its last user set, so a draw that sets only some uniforms
inherits the rest from another pass (the stencil's sepia once drew black on a fresh worker and
right after a full-screen sepia). Here a draw's values are the scene uniforms, its plan's, the
samplers of its inputs, and the preset's custom ``uniforms``; every active uniform of the
program is then set, each time:

- in the project's own shaders an active uniform that none of these gives is a bug in the
  technique's plan: ``UnsetUniformError`` (a test binds every pass of every technique);
- in a program built from edited GLSL (preset ``shaders``/``stages``) it takes its declared
  initial value (``uniform float u_x = 0.5;``) or zero, read once right after linking;
- a sampler nobody binds reads a unit that holds a 1x1 transparent black texture and nothing
  else (``NULL_UNIT``).
"""

from __future__ import annotations

import struct
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import moderngl

from . import raw_gl
from .uniforms import set_uniforms

GL_BOOL_TYPES = frozenset((0x8B56, 0x8B57, 0x8B58, 0x8B59))  # bool, bvec2..4
# Rectangle samplers (moderngl does not know them: set through raw GL).
GL_RECT_SAMPLERS = frozenset((0x8B63, 0x8B64, 0x8DCD, 0x8DD5))
GL_SAMPLER_TYPES = frozenset(
    (
        *range(0x8B5D, 0x8B65),  # sampler1D .. sampler2DRectShadow
        *range(0x8DC0, 0x8DD9),  # arrays, buffers, shadows, int and uint samplers
        *range(0x900C, 0x9010),  # cube map arrays
        *range(0x9108, 0x910E),  # multisample
    )
)
NULL_UNIT = 31  # below GL_MAX_TEXTURE_IMAGE_UNITS (32 on llvmpipe; GL 3.3 promises 16 per stage)


class UnsetUniformError(RuntimeError):
    """A project shader's active uniform that the plan does not give: a technique bug."""


class UniformError(ValueError):
    """A preset's custom uniform value does not fit the uniform's type in the shader."""


@dataclass
class ProgramInfo:
    """A linked program and what binding needs of it: each active uniform's initial value
    (GLSL's initializer or zero), samplers apart, and the files its source came from."""

    program: moderngl.Program
    initial: dict[str, Any]
    samplers: dict[str, int]  # name -> gl_type
    files: tuple[str, ...]

    @classmethod
    def read(cls, program: moderngl.Program, files: tuple[str, ...]) -> ProgramInfo:
        initial: dict[str, Any] = {}
        samplers: dict[str, int] = {}
        for name in program:
            member = program[name]
            if not isinstance(member, moderngl.Uniform):
                continue
            if member.gl_type in GL_SAMPLER_TYPES:
                samplers[name] = member.gl_type
            else:
                initial[name] = member.value
        return cls(program, initial, samplers, files)

    def active(self) -> set[str]:
        return {*self.initial, *self.samplers}

    def release(self) -> None:
        self.program.release()


def bind_uniforms(
    info: ProgramInfo,
    values: Mapping[str, Any],
    samplers: Mapping[str, int],
    custom: Mapping[str, Any],
    *,
    strict: bool,
    what: str,
) -> None:
    """Set every active uniform of ``info.program``: ``values`` (scene and plan uniforms, names
    the program lacks are skipped), ``samplers`` (name -> texture unit, rectangle samplers
    included), then ``custom`` (the preset's) for what neither gives; the rest as the module
    says. ``what`` names the pass in an error."""
    program = info.program
    given = {k: v for k, v in values.items() if k in info.initial}
    extra = {k: v for k, v in custom.items() if k in info.initial and k not in given}
    missing = sorted(
        (info.initial.keys() - given.keys() - extra.keys()) | (info.samplers.keys() - samplers)
    )
    if missing and strict:
        raise UnsetUniformError(
            f"{what}: the plan leaves active uniform(s) {', '.join(missing)} unset"
        )
    for name in info.initial.keys() - given.keys() - extra.keys():
        program[name].value = info.initial[name]
    set_uniforms(program, given)
    for name, value in extra.items():
        member = program[name]
        _check_custom(member, name, value)
        try:
            set_uniforms(program, {name: tuple(value) if isinstance(value, list) else value})
        except (struct.error, TypeError, ValueError):
            raise UniformError(
                f"uniforms.{name}: the shader declares it with {member.dimension} "
                f"component(s); got {value!r}"
            ) from None
    for name, gl_type in info.samplers.items():
        unit = samplers.get(name, NULL_UNIT)
        if gl_type in GL_RECT_SAMPLERS:
            raw_gl.set_sampler(program.glo, name, unit)
        else:
            program[name].value = unit


def _check_custom(member: moderngl.Uniform, name: str, value: Any) -> None:
    if isinstance(value, bool) and member.gl_type not in GL_BOOL_TYPES:
        # Booleans are not numbers: true/false only for a uniform declared bool.
        raise UniformError(
            f"uniforms.{name}: true/false is only for a 'uniform bool'; the shader "
            "declares it with another type, so give a number"
        )
