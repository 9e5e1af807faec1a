"""Whose turn it is at the render worker: one job at a time, the live preview first.

The pool serialises jobs behind a thread lock, which hands the worker to whichever waiting
thread the OS wakes first. When a page opens, its twenty thumbnails would then stand between a
slider drag and its frame. Here the web process queues jobs itself and hands the turn to the
live stream's job first, so a drag never waits behind more than the one job already running.
Requests are not starved when several pages stream at once: after INTERACTIVE_STREAK turns in
a row to the stream, a waiting request gets the next one. Each stream waits with at most one job
(its render loop asks for one turn at a time), so the stream queue is bounded by the number of
open pages; only the request queue needs a cap (`requests_waiting`, see RenderService.call).
"""

from __future__ import annotations

import asyncio
from collections import deque
from collections.abc import Awaitable, Callable
from typing import TypeVar

T = TypeVar("T")

INTERACTIVE = 0  # the live stream
REQUEST = 1  # REST renders, uploads, thumbnails
INTERACTIVE_STREAK = 4


class Turns:
    def __init__(self) -> None:
        self._running = False
        self._queues: dict[int, deque[asyncio.Future[None]]] = {
            INTERACTIVE: deque(),
            REQUEST: deque(),
        }
        self._streak = 0  # interactive turns in a row while a request waited

    @property
    def waiting(self) -> int:
        """Jobs waiting for a turn, streams' and requests' together."""
        return sum(self._waiting_in(priority) for priority in self._queues)

    @property
    def requests_waiting(self) -> int:
        """Requests waiting for a turn: what the request cap counts (never the streams)."""
        return self._waiting_in(REQUEST)

    def _waiting_in(self, priority: int) -> int:
        return sum(1 for fut in self._queues[priority] if not fut.done())

    async def run(self, priority: int, start: Callable[[], Awaitable[T]]) -> T:
        """Wait for a turn, then await `start()`; the turn passes on when that work ends.

        If the caller is cancelled while its work runs (a client went away), the work itself
        goes on in its thread, and the turn passes on only when it really ends."""
        await self._acquire(priority)
        try:
            work = asyncio.ensure_future(start())
        except BaseException:
            self._release()
            raise
        work.add_done_callback(lambda _: self._release())
        return await asyncio.shield(work)

    async def _acquire(self, priority: int) -> None:
        if not self._running and not self.waiting:
            self._running = True
            return
        fut: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        self._queues[priority].append(fut)
        try:
            await fut
        except asyncio.CancelledError:
            if fut.done() and not fut.cancelled():
                self._release()  # the turn was handed over just as the caller gave up
            raise

    def _release(self) -> None:
        while True:
            fut = self._next()
            if fut is None:
                self._running = False
                return
            if not fut.done():  # a waiter that was cancelled is skipped
                fut.set_result(None)
                return

    def _next(self) -> asyncio.Future[None] | None:
        live, requests = self._queues[INTERACTIVE], self._queues[REQUEST]
        if live and not (requests and self._streak >= INTERACTIVE_STREAK):
            if requests:
                self._streak += 1
            return live.popleft()
        self._streak = 0
        return requests.popleft() if requests else None
