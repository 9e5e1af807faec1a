"""Render targets by description, reused within a frame and kept between frames up to a
number of bytes (not a number of targets: one 2048² rgba32f target at 8× MSAA is 640 MiB,
one 512² RGBA8 target 1 MiB).

A frame ``acquire``s a target for each node and ``give_back``s it when its last reader has
run (server/render/executor.py); a later node with the same description gets the same
framebuffer. Between frames the free targets stay, most recently used last, and
``end_frame`` releases the oldest while the free ones exceed the budget: a frame always gets
what it needs, however large, and the worker never keeps more than the budget beyond it.
"""

from __future__ import annotations

import itertools
from collections import OrderedDict
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import Any

import moderngl

from . import raw_gl
from .graph import TargetDesc

# Free targets kept between frames (TOONLAB_TARGET_CACHE_MB): the default preset's targets are
# a few MiB; a 2048² HDR frame at 8x MSAA needs more than this on its own and rebuilds.
DEFAULT_BUDGET = 512 * 1024 * 1024


@dataclass
class Target:
    """A render target: sampled colour texture(s) in ``fbo``; draws go to ``draw_fbo`` (a
    multisampled twin under MSAA, resolved into ``fbo``) and test against ``draw_depth``."""

    fbo: moderngl.Framebuffer
    textures: list[moderngl.Texture]
    draw_fbo: moderngl.Framebuffer
    draw_depth: Any = None
    owned: list[Any] = field(default_factory=list)  # what release() frees (never a shared depth)
    nbytes: int = 0
    serial: int = 0

    @property
    def multisampled(self) -> bool:
        return self.draw_fbo is not self.fbo

    def release(self) -> None:
        for obj in self.owned:
            obj.release()
        self.owned = []


_serials = itertools.count(1)


def make_target(ctx: moderngl.Context, desc: TargetDesc, shared_depth: Any = None) -> Target:
    """Build the GL objects of ``desc``; ``shared_depth`` is the depth (or depth-stencil)
    object of the target it shares (``desc.depth == 'share'``), never released here."""
    w, h = desc.width, desc.height
    owned: list[Any] = []
    textures = []
    for _ in range(desc.outputs):
        tex = ctx.texture((w, h), 4, dtype=desc.dtype)
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        tex.repeat_x = tex.repeat_y = False
        textures.append(tex)
    owned.extend(textures)
    stencil = desc.depth == "stencil" or isinstance(shared_depth, raw_gl.DepthStencil)
    if stencil:
        if desc.samples > 1 or desc.outputs != 1:
            raise ValueError("a stencil target is single-sampled with one output")
        ds = shared_depth if shared_depth is not None else raw_gl.depth_stencil(w, h)
        if shared_depth is None:
            owned.append(ds)
        fbo = ctx.detect_framebuffer(raw_gl.stencil_framebuffer(textures[0].glo, ds))
        owned.insert(0, fbo)  # the framebuffer goes before what it is made of
        return Target(fbo, textures, fbo, ds, owned, desc.bytes(), next(_serials))
    single_depth = None
    if desc.depth == "own":
        single_depth = ctx.depth_renderbuffer((w, h))
        owned.append(single_depth)
    elif desc.depth == "share" and desc.samples <= 1:
        single_depth = shared_depth
    fbo = ctx.framebuffer(textures, single_depth)
    owned.insert(0, fbo)
    if desc.samples <= 1:
        return Target(fbo, textures, fbo, single_depth, owned, desc.bytes(), next(_serials))
    buffers = [
        ctx.renderbuffer((w, h), 4, samples=desc.samples, dtype=desc.dtype)
        for _ in range(desc.outputs)
    ]
    if desc.depth == "own":
        draw_depth = ctx.depth_renderbuffer((w, h), samples=desc.samples)
        owned.append(draw_depth)
    else:
        draw_depth = shared_depth if desc.depth == "share" else None
    draw_fbo = ctx.framebuffer(buffers, draw_depth)
    owned[1:1] = [draw_fbo, *buffers]
    return Target(fbo, textures, draw_fbo, draw_depth, owned, desc.bytes(), next(_serials))


def depends_on(key: Hashable, serial: int) -> bool:
    """Whether a pool key names the object of ``serial`` as one it is built on."""
    if not (isinstance(key, tuple) and len(key) == 2):
        return False
    owners = key[1] if isinstance(key[1], tuple) else (key[1],)
    return serial in owners


class TargetPool:
    """Free targets by key, the oldest released first once they pass ``budget`` bytes."""

    def __init__(
        self,
        ctx: moderngl.Context,
        budget: int = DEFAULT_BUDGET,
        before_release: Callable[[], None] | None = None,
    ) -> None:
        self.ctx = ctx
        self.budget = budget
        self.before_release = before_release
        self.free: OrderedDict[int, tuple[Hashable, Any]] = OrderedDict()  # serial -> entry
        self.in_use: dict[int, Any] = {}
        self.in_use_bytes = 0
        self.peak_bytes = 0  # most bytes in use at once since reset_peak
        self.created = 0

    def acquire(self, key: Hashable, make: Callable[[], Any]) -> Any:
        serial = next((n for n, (k, _) in reversed(self.free.items()) if k == key), None)
        if serial is not None:
            obj = self.free.pop(serial)[1]
        else:
            obj = make()
            obj.serial = obj.serial or next(_serials)
            obj.pool_key = key
            self.created += 1
        self.in_use[obj.serial] = obj
        self.in_use_bytes += obj.nbytes
        self.peak_bytes = max(self.peak_bytes, self.in_use_bytes)
        return obj

    def give_back(self, obj: Any) -> None:
        if self.in_use.pop(obj.serial, None) is None:
            return
        self.in_use_bytes -= obj.nbytes
        self.free[obj.serial] = (obj.pool_key, obj)

    def free_bytes(self) -> int:
        return sum(obj.nbytes for _, obj in self.free.values())

    def end_frame(self) -> None:
        """Release the least recently used free targets beyond the budget."""
        total = self.free_bytes()
        while total > self.budget and self.free:
            _, (_, obj) = self.free.popitem(last=False)
            self._release(obj)
            total = self.free_bytes()  # its release also freed the targets built on it

    def reset_peak(self) -> None:
        self.peak_bytes = self.in_use_bytes

    def held_bytes(self) -> int:
        return self.in_use_bytes + self.free_bytes()

    def _release(self, obj: Any) -> None:
        if self.before_release:
            self.before_release()
        obj.release()
        # Free targets built on it go with it: on its depth buffer (keys (desc, owner serial)),
        # or framebuffers of its textures and others' (keys (kind, (owner serials))).
        for serial, (key, dependent) in list(self.free.items()):
            if serial in self.free and depends_on(key, obj.serial):
                del self.free[serial]
                self._release(dependent)

    def clear(self) -> None:
        for obj in [*self.in_use.values(), *(o for _, o in self.free.values())]:
            self._release(obj)
        self.in_use.clear()
        self.free.clear()
        self.in_use_bytes = 0
