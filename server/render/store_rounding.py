"""How the driver rounds a float to a half float when it stores to an RGBA16F target: Mesa's
llvmpipe truncates toward zero, GPUs usually round to nearest even. A fused post pass rounds
between its effects the way the unfused chain's targets would store (server/render/fusion.py),
so it must know; one tiny render finds out, once per context."""

from __future__ import annotations

from typing import Literal

import moderngl
import numpy as np

HalfRounding = Literal["nearest", "zero"]

_PROBE_VERTEX = """#version 330 core
void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
"""
# 1 + 3/4 of a half ulp at 1.0 (2^-10): nearest rounds up to 1 + 2^-10, toward zero gives 1.
_PROBE_FRAGMENT = """#version 330 core
out vec4 frag_color;
void main() { frag_color = vec4(1.0 + 0.75 / 1024.0); }
"""


def half_float_rounding(ctx: moderngl.Context, idle: moderngl.Framebuffer) -> HalfRounding:
    """``idle`` is bound before the probe's objects are released (moderngl re-binds the last
    framebuffer it bound: a released one is GL_INVALID_OPERATION later)."""
    tex = ctx.texture((1, 1), 4, dtype="f2")
    fbo = ctx.framebuffer([tex])
    program = ctx.program(vertex_shader=_PROBE_VERTEX, fragment_shader=_PROBE_FRAGMENT)
    vao = ctx.vertex_array(program, [])
    try:
        fbo.use()
        ctx.disable(moderngl.BLEND)
        vao.render(moderngl.TRIANGLES, vertices=3)
        value = float(np.frombuffer(tex.read(), dtype=np.float16)[0])
    finally:
        idle.use()
        for obj in (vao, program, fbo, tex):
            obj.release()
    return "zero" if value == 1.0 else "nearest"
