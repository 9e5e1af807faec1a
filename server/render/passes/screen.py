"""Full-screen passes: a ScreenPass program over its input targets, and the composite that lays
an ink layer over the image (premultiplied source-over, the layer's MSAA coverage as alpha).

Two ways to cover the screen: ``post/fullscreen.vert``'s one attribute-less triangle, or the
lecture's form, taken when the program has an ``in_position`` attribute
(``post/screen_quad.vert``): two triangles whose positions and texture coordinates are both
pixel coordinates in [0,w]x[0,h], mapped to [-1,1]^2 by the slide's projection matrix
(``pixel_projection``, the old glOrtho(0, w, 0, h, -1, 1)), set as ``u_screen_proj``.
"""

from __future__ import annotations

import moderngl
import numpy as np

from .. import raw_gl
from ..camera import gl_matrix
from ..gpu_cache import Target
from ..plan import IMAGE, ProgramSpec, ScreenPass
from ..uniforms import set_uniforms
from .frame import FrameState

QUAD_FORMAT = ("2f 2f", ("in_position", "in_texcoord"))


def pixel_projection(width: int, height: int) -> np.ndarray:
    """The slide's matrix: pixel coordinates [0,w]x[0,h] to normalised device [-1,1]^2."""
    return np.array(
        [
            [2.0 / width, 0.0, 0.0, -1.0],
            [0.0, 2.0 / height, 0.0, -1.0],
            [0.0, 0.0, -1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def quad_rows(width: int, height: int) -> np.ndarray:
    """Two triangles covering [0,w]x[0,h]: (x, y, s, t) per vertex, texture coordinates in
    pixels too (what a rectangle texture takes)."""
    w, h = float(width), float(height)
    corners = [(0, 0), (w, 0), (w, h), (0, 0), (w, h), (0, h)]
    return np.array([(x, y, x, y) for x, y in corners], dtype=np.float32)


COMPOSITE_PROGRAM = ProgramSpec("post/fullscreen.vert", "post/layer_over.frag")


def fullscreen(frame: FrameState, target: Target, program: moderngl.Program) -> None:
    target.fbo.use()
    ctx = frame.ctx
    ctx.disable(moderngl.DEPTH_TEST)
    ctx.disable(moderngl.CULL_FACE)
    if "in_position" in program:
        w, h = frame.width, frame.height
        set_uniforms(program, {"u_screen_proj": gl_matrix(pixel_projection(w, h))})
        fmt, names = QUAD_FORMAT
        quad = frame.cache.rows_buffer(f"screen_quad:{w}x{h}", lambda: quad_rows(w, h), fmt, names)
        frame.cache.vao(program, quad).render(moderngl.TRIANGLES, vertices=quad.index_count)
        return
    key = ("fullscreen", frame.cache.serial(program))
    vao = frame.cache.vaos.get(key)
    if vao is None:
        vao = frame.cache.vaos.put(key, ctx.vertex_array(program, []))
    vao.render(moderngl.TRIANGLES, vertices=3)


def run_screen(frame: FrameState, step: ScreenPass, image: Target) -> Target:
    program = frame.cache.program(step.program, frame.files)
    set_uniforms(program, frame.common)
    set_uniforms(program, step.uniforms)
    unit = 0
    for sampler, name in step.inputs.items():
        source = image if name == IMAGE else frame.targets[name]
        if sampler in step.rect_inputs:
            bind_rect_input(frame, source, name, unit, program, sampler)
            unit += 1
            continue
        # An input with several attachments binds them as SAMPLER, SAMPLER_1, SAMPLER_2, …
        for k, tex in enumerate(source.textures):
            tex.use(location=unit)
            set_uniforms(program, {sampler if k == 0 else f"{sampler}_{k}": unit})
            unit += 1
    for name, spec in step.textures.items():
        frame.cache.texture(spec).use(location=unit)
        set_uniforms(program, {name: unit})
        unit += 1
    if step.stencil is not None:
        return _run_stenciled(frame, step, program)
    target = frame.color_target(
        f"screen:{step.name}",
        samples=1,
        dtype=frame.image_dtype(step.dtype) if step.advances else step.dtype,
        outputs=step.outputs,
        depth=False,
    )
    fullscreen(frame, target, program)
    return target


def stencil_target(frame: FrameState, step: ScreenPass) -> Target:
    """The colour target ``step.name`` of a stencil group, on the group's one depth-stencil
    renderbuffer (both raw GL; the framebuffer wrapped by moderngl's detect_framebuffer)."""
    assert step.stencil is not None
    ctx, w, h = frame.ctx, frame.width, frame.height
    ds_key = ("depth_stencil", step.stencil.group, w, h)
    ds = frame.cache.targets.get(ds_key)
    if ds is None:
        ds = frame.cache.targets.put(ds_key, raw_gl.depth_stencil(w, h))

    dtype = frame.image_dtype(step.dtype) if step.advances else step.dtype

    def make() -> Target:
        tex = ctx.texture((w, h), 4, dtype=dtype)
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        tex.repeat_x = tex.repeat_y = False
        fbo = ctx.detect_framebuffer(raw_gl.stencil_framebuffer(tex.glo, ds))
        return Target(fbo, [tex])

    key = ("stencil", step.stencil.group, step.name, w, h, dtype, frame.cache.serial(ds))
    return frame.cache.target(key, make)


def _run_stenciled(frame: FrameState, step: ScreenPass, program: moderngl.Program) -> Target:
    assert step.stencil is not None
    use = step.stencil
    target = stencil_target(frame, step)
    target.fbo.use()
    if use.clear:
        # A mark target's alpha holds the stencil value (post/stencil_mark.frag): 0 unmarked.
        target.fbo.clear(0.0, 0.0, 0.0, 0.0 if use.op == "mark" else 1.0)
        if use.op == "mark":
            raw_gl.clear_stencil()
    if use.op == "mark":
        raw_gl.stencil_mark(use.ref)
    else:
        raw_gl.stencil_equal(use.ref)
    try:
        fullscreen(frame, target, program)
    finally:
        raw_gl.stencil_off()
    return target


def bind_rect_input(
    frame: FrameState,
    source: Target,
    name: str,
    unit: int,
    program: moderngl.Program,
    sampler: str,
) -> None:
    """A real GL_TEXTURE_RECTANGLE holding ``source``'s first attachment, on ``unit``."""
    tex = source.textures[0]
    w, h = tex.size
    key = ("rect", name, w, h, tex.dtype)
    rect = frame.cache.targets.get(key)
    if rect is None:
        rect = frame.cache.targets.put(key, raw_gl.rect_texture(w, h, tex.dtype))
    raw_gl.copy_to_rect(rect, source.fbo.glo)
    raw_gl.bind_rect(rect, unit, program.glo, sampler)


def composite(frame: FrameState, image: Target, layer: Target, name: str) -> Target:
    program = frame.cache.program(COMPOSITE_PROGRAM, frame.files)
    image.textures[0].use(location=0)
    layer.textures[0].use(location=1)
    set_uniforms(program, {"u_image": 0, "u_layer": 1})
    target = frame.color_target(
        f"composite:{name}", samples=1, dtype=frame.image_dtype("f1"), depth=False
    )
    fullscreen(frame, target, program)
    return target
