"""The web process's handle on rendering: async calls into the worker pool, never GL here."""

from __future__ import annotations

import hashlib
import json
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from time import perf_counter
from typing import Any, TypeVar

from ..preset import Preset
from ..worker.pool import WorkerPool
from ..worker.protocol import (
    GlJob,
    ImageJob,
    Job,
    Op,
    ProbeJob,
    RenderJob,
    VectorJob,
    WorkerError,
    render_job,
)
from .turns import INTERACTIVE, REQUEST, Turns


class Busy(WorkerError):
    """Too many requests are already waiting."""


@dataclass(frozen=True)
class RenderArgs:
    """What to render: a validated preset, a target name, a time in seconds, and Shadertoy's
    mouse (x, y, click x, click y in pixels) and frame number."""

    preset: Preset
    target: str = "final"
    time: float = 0.0
    mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    frame: int = 0

    def job(self) -> RenderJob:
        return RenderJob(
            op=Op.RENDER,
            preset=self.preset.model_dump(mode="json"),
            target=self.target,
            time=self.time,
            mouse=list(self.mouse),
            frame=self.frame,
        )


Args = TypeVar("Args", bound=RenderArgs)


class RenderService:
    def __init__(self, pool: WorkerPool, shaders_dir: Path, max_waiting: int = 16) -> None:
        self.pool = pool
        self.shaders_dir = shaders_dir
        self.turns = Turns()
        self.max_waiting = max_waiting
        self._png_cache: OrderedDict[str, dict[str, Any]] = OrderedDict()

    async def call(
        self, job: Job, deadline: float | None = None, interactive: bool = False
    ) -> dict[str, Any]:
        """Run a worker job in a thread, in turn. A live stream has at most one job queued by
        design, so only requests are capped (a 503 rather than an ever longer queue), and only
        waiting requests count against the cap: however many pages stream, requests are served
        (every INTERACTIVE_STREAK + 1-th turn at worst, see turns.py)."""
        waiting = self.turns.requests_waiting
        if not interactive and waiting >= self.max_waiting:
            raise Busy("busy", f"{waiting} requests are already waiting; try again shortly")
        return await self.turns.run(
            INTERACTIVE if interactive else REQUEST,
            lambda: self.pool.call_async(job, deadline),
        )

    async def render(
        self,
        preset: Preset,
        target: str = "final",
        time: float = 0.0,
        cache: bool = False,
    ) -> dict[str, Any]:
        """Render to PNG in the worker, as a request; ``cache`` keeps recent results by content
        (thumbnails). The live stream renders through `render_newest` instead."""
        body = preset.model_dump(mode="json")
        key = ""
        if cache:
            key = hashlib.sha256(
                json.dumps([body, target, time, self._shaders_stamp()], sort_keys=True).encode()
            ).hexdigest()
            hit = self._png_cache.get(key)
            if hit is not None:
                self._png_cache.move_to_end(key)
                return hit
        start = perf_counter()
        reply = await self.call(render_job(body, target, time))
        # Worker job including the pipe and the thread hop: what serving adds to a render.
        reply["roundtrip_ms"] = (perf_counter() - start) * 1000.0
        if cache:
            self._png_cache[key] = reply
            while len(self._png_cache) > 64:
                self._png_cache.popitem(last=False)
        return reply

    async def probe(
        self, preset: Preset, target: str, time: float, x: int, y: int
    ) -> dict[str, Any]:
        """The raw values of ``target`` at pixel (x, y), rendered in the worker as a request."""
        body = preset.model_dump(mode="json")
        return await self.call(
            ProbeJob(op=Op.PROBE, preset=body, target=target, time=time, x=x, y=y)
        )

    async def vector(
        self, preset: Preset, fmt: str, time: float, hidden: bool = False, underlay: bool = False
    ) -> dict[str, Any]:
        """The visible edges as SVG or PDF bytes, made in the worker as a request."""
        job = VectorJob(
            op=Op.VECTOR,
            preset=preset.model_dump(mode="json"),
            target="final",
            time=time,
            format=fmt,
            hidden=hidden,
            underlay=underlay,
        )
        start = perf_counter()
        reply = await self.call(job)
        reply["roundtrip_ms"] = (perf_counter() - start) * 1000.0
        return reply

    async def image(
        self, preset: Preset, target: str, time: float, fmt: str, quality: int | None = None
    ) -> dict[str, Any]:
        """The target as an image file other than the 8-bit PNG (``fmt``: a key of
        render/image_format_names.py FORMATS), made in the worker as a request."""
        job = ImageJob(
            op=Op.IMAGE,
            preset=preset.model_dump(mode="json"),
            target=target,
            time=time,
            format=fmt,
            quality=quality,
        )
        start = perf_counter()
        reply = await self.call(job)
        reply["roundtrip_ms"] = (perf_counter() - start) * 1000.0
        return reply

    async def render_newest(
        self, take: Callable[[], Args | None]
    ) -> tuple[Args, dict[str, Any]] | None:
        """The live stream's render: wait for a turn ahead of requests, and only when it comes
        ask `take` what to render. A state that arrived while the stream waited thus replaces
        the one it queued for (latest wins in the queue too), and a stream never has more
        than this one job waiting. None when `take` has nothing to render (the worker is not
        called); otherwise what was taken and the worker's reply."""
        taken: Args | None = None

        async def start() -> dict[str, Any] | None:
            nonlocal taken
            taken = take()
            if taken is None:
                return None
            begun = perf_counter()
            reply = await self.pool.call_async(taken.job())
            reply["roundtrip_ms"] = (perf_counter() - begun) * 1000.0  # as render()'s
            return reply

        reply = await self.turns.run(INTERACTIVE, start)
        if taken is None or reply is None:
            return None
        return taken, reply

    def _shaders_stamp(self) -> list[tuple[str, int]]:
        """Which shader files exist and when they changed: a cached image must follow edits."""
        return sorted(
            (str(p.relative_to(self.shaders_dir)), p.stat().st_mtime_ns)
            for p in self.shaders_dir.rglob("*")
            if p.is_file()
        )

    async def gl_info(self) -> dict[str, Any]:
        return (await self.call(GlJob(op=Op.GL)))["gl"]
