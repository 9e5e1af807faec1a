"""A LayerPass: mesh draws into a fresh transparent RGBA target with its own depth, resolved
from MSAA like the scene pass. Ink drawn this way is depth-tested against the draws before it
in the same layer (a depth-only pre-pass of the mesh hides what the surface hides)."""

from __future__ import annotations

from ..gpu_cache import Target
from ..plan import LayerPass
from .frame import FrameState
from .mesh_draw import draw_mesh


def run_layer(frame: FrameState, layer: LayerPass) -> Target:
    target = frame.color_target(f"layer:{layer.name}")
    draw_fbo = target.extra[0] if target.extra else target.fbo
    draw_fbo.use()
    draw_fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
    for draw in layer.draws:
        draw_mesh(frame, draw_fbo, draw)
    if target.extra:
        frame.ctx.copy_framebuffer(target.fbo, draw_fbo)
    frame.layers.add(layer.name)
    return target
