"""Full-screen passes: a ScreenPass program over its input targets, and the composite that lays
an ink layer over the image (premultiplied source-over, the layer's MSAA coverage as alpha)."""

from __future__ import annotations

import moderngl

from ..gpu_cache import Target
from ..plan import IMAGE, ProgramSpec, ScreenPass
from ..uniforms import set_uniforms
from .frame import FrameState

COMPOSITE_PROGRAM = ProgramSpec("post/fullscreen.vert", "post/layer_over.frag")


def fullscreen(frame: FrameState, target: Target, program: moderngl.Program) -> None:
    target.fbo.use()
    ctx = frame.ctx
    ctx.disable(moderngl.DEPTH_TEST)
    ctx.disable(moderngl.CULL_FACE)
    key = ("fullscreen", program.glo)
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
        # An input with several attachments binds them as SAMPLER, SAMPLER_1, SAMPLER_2, …
        for k, tex in enumerate(source.textures):
            tex.use(location=unit)
            set_uniforms(program, {sampler if k == 0 else f"{sampler}_{k}": unit})
            unit += 1
    for name, spec in step.textures.items():
        frame.cache.texture(spec).use(location=unit)
        set_uniforms(program, {name: unit})
        unit += 1
    target = frame.color_target(
        f"screen:{step.name}", samples=1, dtype=step.dtype, outputs=step.outputs, depth=False
    )
    fullscreen(frame, target, program)
    return target


def composite(frame: FrameState, image: Target, layer: Target, name: str) -> Target:
    program = frame.cache.program(COMPOSITE_PROGRAM, frame.files)
    image.textures[0].use(location=0)
    layer.textures[0].use(location=1)
    set_uniforms(program, {"u_image": 0, "u_layer": 1})
    target = frame.color_target(f"composite:{name}", samples=1, depth=False)
    fullscreen(frame, target, program)
    return target
