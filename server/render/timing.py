"""GPU time of each pass of a frame, from GL timer queries (GL_TIME_ELAPSED).

The renderer wraps its scene pass, the G-buffer and every plan pass in ``PassTimer.measure``;
the results are read after the frame's pixels (reading a query waits for the GPU, which the
read-back does anyway). Time-elapsed queries cannot nest, and the passes never do.

Passes of one name (a stencil group's draws build one target) add up to one entry, so the
names are exactly the targets the frame made, in order. Queries are kept and reused across
frames: a frame creates no GL objects for timing once the pool is big enough.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import moderngl

# What Mesa's llvmpipe answers for the first timer query of a context that does any work: no
# time at all (seen on Mesa 22 / LLVM 15). Never shown as 4295 ms.
INVALID_NS = 0xFFFFFFFF


class PassTimer:
    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._pool: list[moderngl.Query] = []
        self._used: list[tuple[str, moderngl.Query]] = []
        self._warm_up()

    def _warm_up(self) -> None:
        """Spend the context's first timer query on a tiny clear, so no pass gets it."""
        fbo = self.ctx.simple_framebuffer((1, 1))
        query = self.ctx.query(time=True)
        with query:
            fbo.use()
            fbo.clear(0.0, 0.0, 0.0, 0.0)
        _ = query.elapsed
        self._pool.append(query)  # moderngl 5 cannot release a query: it is reused
        # Kept, not released: releasing the bound framebuffer leaves moderngl's idea of the
        # bound one dangling (GL_INVALID_OPERATION on the next frame's first draw).
        self._warm_fbo = fbo

    def start_frame(self) -> None:
        self._used = []

    @contextmanager
    def measure(self, name: str) -> Iterator[None]:
        index = len(self._used)
        if index == len(self._pool):
            self._pool.append(self.ctx.query(time=True))
        query = self._pool[index]
        self._used.append((name, query))
        with query:
            yield

    def results(self) -> list[dict[str, float | str | None]]:
        """[{name, ms}] in pass order, one per name; ms is None where the driver gave no time."""
        totals: dict[str, float | None] = {}
        for name, query in self._used:
            ns = query.elapsed
            ms = None if ns == INVALID_NS or ns < 0 else ns / 1e6
            if name in totals:
                before = totals[name]
                totals[name] = None if before is None or ms is None else before + ms
            else:
                totals[name] = ms
        return [
            {"name": name, "ms": None if ms is None else round(ms, 3)}
            for name, ms in totals.items()
        ]
