"""Whose turn it is at the render worker: one job at a time, the live preview first.

The pool serialises jobs behind a thread lock, which hands the worker to whichever waiting
thread the OS wakes first. When a page opens, its twenty thumbnails would then stand between a
slider drag and its frame. Here the web process queues jobs itself and hands the turn to the
most urgent waiter (lowest priority number, then first come), so the stream never waits behind
more than the one job already running.
"""

from __future__ import annotations

import asyncio
import heapq
import itertools
from collections.abc import Awaitable, Callable
from typing import TypeVar

T = TypeVar("T")

# Priorities: smaller goes first.
INTERACTIVE = 0  # the live stream
REQUEST = 1  # REST renders, uploads, thumbnails


class Turns:
    def __init__(self) -> None:
        self._running = False
        self._waiting: list[tuple[int, int, asyncio.Future[None]]] = []
        self._order = itertools.count()

    @property
    def waiting(self) -> int:
        return sum(1 for *_, fut in self._waiting if not fut.done())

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
        if not self._running and not self._waiting:
            self._running = True
            return
        fut: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        heapq.heappush(self._waiting, (priority, next(self._order), fut))
        try:
            await fut
        except asyncio.CancelledError:
            if fut.done() and not fut.cancelled():
                self._release()  # the turn was handed over just as the caller gave up
            raise

    def _release(self) -> None:
        while self._waiting:
            *_, fut = heapq.heappop(self._waiting)
            if not fut.done():  # a waiter that was cancelled is skipped
                fut.set_result(None)
                return
        self._running = False
