"""Applying a draw's ``GLState``: every bit, every time, nothing restored afterwards.

Nothing here reads the current state: a draw's result then cannot depend on what the draw
before it left (an enabled cull, a polygon offset, a stencil test, a colour mask, a scissor).
moderngl keeps viewport, scissor and the colour and depth write masks on the framebuffer and
applies them in ``use()``; the rest is context state; the stencil test is raw GL (moderngl has
none).
"""

from __future__ import annotations

import moderngl

from . import raw_gl
from .graph import GLState

CULL_FACES = {"front": "front", "back": "back"}
# moderngl spells the constant functions as digits.
DEPTH_FUNCS = {"always": "1", "never": "0"}


def bind_framebuffer(fbo: moderngl.Framebuffer, state: GLState) -> None:
    """Bind ``fbo`` with the state's viewport, scissor and write masks."""
    w, h = fbo.size
    fbo.viewport = state.viewport or (0, 0, w, h)
    fbo.scissor = state.scissor  # None: the scissor test is off
    # One mask per colour attachment (moderngl wants a tuple of masks for several); an
    # attachment the draw does not write gets none.
    count = len(fbo.color_attachments or ())
    if count <= 1:
        fbo.color_mask = state.color_mask
    else:
        written = state.attachments or (True,) * count
        off = (False,) * 4
        fbo.color_mask = tuple(
            state.color_mask if k < len(written) and written[k] else off for k in range(count)
        )
    fbo.depth_mask = state.depth_write
    fbo.use()


def apply_state(ctx: moderngl.Context, fbo: moderngl.Framebuffer, state: GLState) -> None:
    bind_framebuffer(fbo, state)
    if state.depth_test:
        ctx.enable(moderngl.DEPTH_TEST)
    else:
        ctx.disable(moderngl.DEPTH_TEST)
    ctx.depth_func = DEPTH_FUNCS.get(state.depth_func, state.depth_func)
    if state.cull == "none":
        ctx.disable(moderngl.CULL_FACE)
    else:
        ctx.enable(moderngl.CULL_FACE)
        ctx.cull_face = CULL_FACES[state.cull]
    ctx.front_face = state.front_face
    ctx.polygon_offset = state.polygon_offset
    if state.blend is None:
        ctx.disable(moderngl.BLEND)
    else:
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = state.blend
    if state.stencil is None:
        raw_gl.stencil_off()
    elif state.stencil.op == "mark":
        raw_gl.stencil_mark(state.stencil.ref)
    else:
        raw_gl.stencil_equal(state.stencil.ref)
