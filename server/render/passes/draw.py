"""One ``Draw`` of a frame graph node: bind its inputs and textures to units, set every active
uniform (binding.py), apply its whole GL state (gl_state.py), draw its geometry."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import moderngl

from .. import raw_gl
from ..binding import bind_uniforms
from ..gl_state import apply_state
from ..graph import Draw
from ..target_pool import Target, TargetPool
from . import mesh_draw
from .frame import FrameState
from .screen import draw_screen, screen_uniforms


def run_draw(
    frame: FrameState,
    target: Target,
    draw: Draw,
    live: Mapping[str, Target],
    pool: TargetPool,
    what: str,
) -> None:
    if draw.geometry == "blit":
        apply_state(frame.ctx, target.draw_fbo, draw.state)  # its scissor and viewport
        source = live[draw.inputs["u_image"]]
        raw_gl.blit_color(source.fbo.glo, target.draw_fbo.glo, target.fbo.size)
        return
    info = frame.cache.program_info(draw.program, frame.files)
    program = info.program
    samplers: dict[str, int] = {}
    borrowed: list[Any] = []
    unit = 0
    for sampler, name in draw.inputs.items():
        source = live[name]
        if sampler in draw.rect_inputs:
            borrowed.append(rect_copy(source, pool))
            raw_gl.bind_rect(borrowed[-1], unit)
            samplers[sampler] = unit
            unit += 1
            continue
        # An input with several attachments binds them as SAMPLER, SAMPLER_1, SAMPLER_2, …
        for k, tex in enumerate(source.textures):
            tex.use(location=unit)
            samplers[sampler if k == 0 else f"{sampler}_{k}"] = unit
            unit += 1
    for name, spec in draw.textures.items():
        frame.cache.texture(spec).use(location=unit)
        samplers[name] = unit
        unit += 1
    values = {**frame.common, **draw.uniforms}
    if draw.geometry == "screen":
        values.update(screen_uniforms(frame, program))
    edited = frame.files.edited(info.files, draw.program.files())
    try:
        bind_uniforms(info, values, samplers, frame.custom, strict=not edited, what=what)
        apply_state(frame.ctx, target.draw_fbo, draw.state)
        if draw.feedback:  # it reads the texture it writes: earlier writes must be visible
            raw_gl.texture_barrier()
        if draw.geometry == "screen":
            draw_screen(frame, program)
        else:
            buffer = mesh_draw.geometry_buffer(
                frame, draw.geometry, draw.crease_angle, draw.view_cull
            )
            if draw.view_cull is not None:
                buffer = mesh_draw.view_subset(frame, draw, buffer)
            if buffer.index_count:
                mode = moderngl.LINES if draw.geometry == "edge_lines" else moderngl.TRIANGLES
                frame.cache.vao(program, buffer).render(mode, vertices=buffer.index_count)
    finally:
        for rect in borrowed:
            pool.give_back(rect)


def rect_copy(source: Target, pool: TargetPool) -> raw_gl.RectTexture:
    """A GL_TEXTURE_RECTANGLE holding ``source``'s first attachment (a pooled texture)."""
    tex = source.textures[0]
    w, h = tex.size
    rect = pool.acquire(("rect", w, h, tex.dtype), lambda: raw_gl.rect_texture(w, h, tex.dtype))
    raw_gl.copy_to_rect(rect, source.fbo.glo)
    return rect
