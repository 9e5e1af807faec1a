"""A LayerPass: mesh draws into a transparent RGBA layer, resolved from MSAA like the scene
pass, then (usually) laid over the image.

By default the layer shares the scene pass's depth buffer: ink is depth-tested against the
surface as the scene drew it, at no extra mesh draw, and writes no depth (a later layer still
sees the surface, not earlier ink). A layer with ``depth="own"`` gets a fresh depth buffer
instead, for draws that build their own occlusion (a depth-only pre-pass of their own).
"""

from __future__ import annotations

from dataclasses import replace

from ..gpu_cache import Target
from ..plan import LayerPass
from .frame import FrameState
from .mesh_draw import draw_mesh


def run_layer(frame: FrameState, layer: LayerPass) -> Target:
    shared = layer.depth == "scene"
    if shared:
        target = frame.layer_target(f"layer:{layer.name}")
    else:
        target = frame.color_target(f"layer:{layer.name}")
    draw_fbo = target.extra[0] if target.extra else target.fbo
    # moderngl's clear clears depth too; glClear honours the depth mask, so a shared layer
    # masks depth writes first and clears its colour only.
    draw_fbo.depth_mask = not shared
    draw_fbo.use()
    draw_fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
    draw_fbo.depth_mask = True
    for draw in layer.draws:
        draw_mesh(frame, draw_fbo, replace(draw, depth_write=False) if shared else draw)
    if target.extra:
        frame.ctx.copy_framebuffer(target.fbo, draw_fbo)
    frame.layers.add(layer.name)
    return target
