"""Running a frame graph: only the nodes the asked target depends on, each into a pooled
target that is handed back when its last reader has run.

For each node: acquire a target by its description (sharing the depth buffer of the target
it names), clear it, run its draws (each applying its whole state: passes/draw.py), resolve a
multisampled twin. A target stays alive while a later node reads it, or when it was asked for
(``want``, ``keep``); otherwise its framebuffer goes back to the pool at once, where the next
node with the same description takes it. The asked targets stay valid until the next frame.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import replace

import numpy as np

from . import raw_gl
from .binding import NULL_UNIT
from .gl_state import bind_framebuffer
from .graph import Clear, FrameGraph, GLState, Node, TargetDesc
from .passes.draw import run_draw
from .passes.frame import FrameState
from .plan import TextureSpec
from .target_pool import Target, TargetPool, make_target
from .timing import PassTimer

NULL_TEXTURE = TextureSpec(np.zeros((1, 1, 4), dtype=np.uint8))
CLEAR_STATE = GLState(depth_write=True)  # clears write every channel and depth, unscissored


class Executor:
    def __init__(self, pool: TargetPool, timer: PassTimer) -> None:
        self.pool = pool
        self.timer = timer
        self.held: list[Target] = []  # the last frame's asked targets, until the next frame

    def run(
        self, graph: FrameGraph, frame: FrameState, want: str, keep: Collection[str] = ()
    ) -> dict[str, Target]:
        """Run what ``want`` (and ``keep``) need; return the live targets by name, those asked
        for among them."""
        for target in self.held:
            self.pool.give_back(target)
        self.held = []
        self.pool.reset_peak()
        asked = {graph.node_of(want), *(graph.node_of(k) for k in keep)}
        nodes = graph.needed(asked)
        last_read: dict[str, int] = {}
        for i, node in enumerate(nodes):
            for name in node.reads():
                last_read[name] = i
        frame.cache.texture(NULL_TEXTURE).use(location=NULL_UNIT)
        live: dict[str, Target] = {}
        before = set(self.pool.in_use)  # none of this frame's yet: the held ones went back
        try:
            for i, node in enumerate(nodes):
                with self.timer.measure(node.timer_name or node.target):
                    if node.in_place:
                        target = self._in_place(frame, node, live)
                    elif node.attached:
                        target = self._with_attached(frame, node, live)
                    else:
                        target = self._acquire(frame, node.desc, live)
                        self._draw(frame, node, target, live)
                live[node.target] = target
                for name in {*node.reads(), *node.makes()}:
                    if last_read.get(name, -1) <= i and name not in asked and name in live:
                        self.pool.give_back(live.pop(name))
        except BaseException:
            # Everything this frame took goes back, live or not: a node that failed mid-draw
            # (a shader that does not compile, a refused draw) holds targets no name reaches.
            for serial in set(self.pool.in_use) - before:
                self.pool.give_back(self.pool.in_use[serial])
            raise
        self.held = list(live.values())
        return live

    def _draw(self, frame: FrameState, node: Node, target: Target, live: dict) -> None:
        self._clear(target, node.clear)
        self._draw_only(frame, node, target, live)
        self._resolve(frame, target)

    def _draw_only(self, frame: FrameState, node: Node, target: Target, live: dict) -> None:
        for k, draw in enumerate(node.draws):
            run_draw(frame, target, draw, live, self.pool, f"{node.target}[{k}]")

    def _with_attached(self, frame: FrameState, node: Node, live: dict[str, Target]) -> Target:
        """A node whose draws also write a target of its own at location 1: both pooled by
        their descriptions and cleared through their own framebuffers, drawn through one that
        has both (pooled, released with either); the attached one goes live under its name."""
        attached = node.attached
        assert attached is not None and node.desc.samples <= 1
        target = self._acquire(frame, node.desc, live)
        second = self._acquire(frame, attached.desc, live)

        def make() -> Target:
            textures = [*target.textures, *second.textures]
            fbo = frame.ctx.framebuffer(textures, target.draw_depth)
            return Target(fbo, textures, fbo, target.draw_depth, [fbo])

        view = self.pool.acquire(("attached", (target.serial, second.serial)), make)
        try:
            self._clear(target, node.clear)
            self._clear(second, attached.clear)
            self._draw_only(frame, node, view, live)
        finally:
            self.pool.give_back(view)
        live[attached.target] = second
        return target

    def _in_place(self, frame: FrameState, node: Node, live: dict[str, Target]) -> Target:
        """Draw into ``node.in_place``'s texture through a framebuffer of it and a depth-stencil
        buffer (pooled, released with the target), then hand the target on under the node's
        name: the lowering made sure nothing else reads it or asked for it."""
        assert node.in_place is not None
        source = live[node.in_place]
        w, h = node.desc.width, node.desc.height

        def make() -> Target:
            ds = raw_gl.depth_stencil(w, h)
            fbo = frame.ctx.detect_framebuffer(
                raw_gl.stencil_framebuffer(source.textures[0].glo, ds)
            )
            return Target(fbo, source.textures, fbo, ds, [fbo, ds], w * h * 4)

        view = self.pool.acquire(("in_place", source.serial), make)
        try:
            self._draw(frame, node, view, live)
        finally:
            self.pool.give_back(view)
        del live[node.in_place]  # taken over, not handed back: it is the node's now
        return source

    def end_frame(self) -> None:
        self.pool.end_frame()

    def _acquire(self, frame: FrameState, desc: TargetDesc, live: dict[str, Target]) -> Target:
        owner = live[desc.share_depth] if desc.share_depth else None
        shared = owner.draw_depth if owner is not None else None
        # A target built on another's depth buffer is keyed by that target's serial (never
        # reused, unlike GL names), and released with it (TargetPool.depends_on).
        key = (desc, owner.serial if owner is not None else None)
        return self.pool.acquire(key, lambda: make_target(frame.ctx, desc, shared))

    @staticmethod
    def _clear(target: Target, clear: Clear | None) -> None:
        if clear is None:
            return
        fbo = target.draw_fbo
        if clear.color is not None or clear.depth is not None:
            # glClear honours the write masks and the scissor: open them, except depth when
            # the node keeps a shared depth buffer (a layer tests ink against the scene's).
            state = CLEAR_STATE if clear.depth is not None else GLState(depth_write=False)
            if clear.color is None:
                state = replace(state, color_mask=(False,) * 4)
            bind_framebuffer(fbo, state)
            fbo.clear(
                *(clear.color or (0.0,) * 4), depth=1.0 if clear.depth is None else clear.depth
            )
        if clear.stencil is not None:
            bind_framebuffer(fbo, CLEAR_STATE)
            raw_gl.clear_stencil(clear.stencil)

    @staticmethod
    def _resolve(frame: FrameState, target: Target) -> None:
        if target.multisampled:
            bind_framebuffer(target.draw_fbo, CLEAR_STATE)  # a blit honours the scissor
            frame.ctx.copy_framebuffer(target.fbo, target.draw_fbo)
