"""The web process's handle on rendering: async calls into the worker pool, never GL here."""

from __future__ import annotations

import asyncio
import hashlib
import json
from collections import OrderedDict
from pathlib import Path
from time import perf_counter
from typing import Any

from ..preset import Preset
from ..worker.pool import WorkerPool
from ..worker.protocol import WorkerError
from .turns import INTERACTIVE, REQUEST, Turns


class Busy(WorkerError):
    """Too many renders are already waiting."""


class RenderService:
    def __init__(self, pool: WorkerPool, shaders_dir: Path, max_waiting: int = 16) -> None:
        self.pool = pool
        self.shaders_dir = shaders_dir
        self.turns = Turns()
        self.max_waiting = max_waiting
        self._png_cache: OrderedDict[str, dict[str, Any]] = OrderedDict()

    async def call(
        self, job: dict[str, Any], deadline: float | None = None, interactive: bool = False
    ) -> dict[str, Any]:
        """Run a worker job in a thread, in turn. A live stream has at most one job queued by
        design, so only requests are capped (a 503 rather than an ever longer queue)."""
        if not interactive and self.turns.waiting >= self.max_waiting:
            raise Busy(
                "busy", f"{self.turns.waiting} renders are already waiting; try again shortly"
            )
        return await self.turns.run(
            INTERACTIVE if interactive else REQUEST,
            lambda: asyncio.to_thread(self.pool.call, job, deadline),
        )

    async def render(
        self,
        preset: Preset,
        target: str = "final",
        time: float = 0.0,
        cache: bool = False,
        interactive: bool = False,
    ) -> dict[str, Any]:
        """Render to PNG in the worker; ``cache`` keeps recent results by content (thumbnails);
        ``interactive`` (the live stream) goes ahead of queued requests."""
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
        job = {"op": "render", "preset": body, "target": target, "time": time}
        reply = await self.call(job, interactive=interactive)
        # Worker job including the pipe and the thread hop: what serving adds to a render.
        reply["roundtrip_ms"] = (perf_counter() - start) * 1000.0
        if cache:
            self._png_cache[key] = reply
            while len(self._png_cache) > 64:
                self._png_cache.popitem(last=False)
        return reply

    def _shaders_stamp(self) -> list[tuple[str, int]]:
        """Which shader files exist and when they changed: a cached image must follow edits."""
        return sorted(
            (str(p.relative_to(self.shaders_dir)), p.stat().st_mtime_ns)
            for p in self.shaders_dir.rglob("*")
            if p.is_file()
        )

    async def gl_info(self) -> dict[str, Any]:
        return (await self.call({"op": "gl"}))["gl"]
