"""Work done for one HTTP request that stops when its client hangs up.

A request's handler is not cancelled when its connection closes: a render still waiting for its
turn would render for nobody, and a sheet would go on through all its cells. Here the work runs
beside a watcher of the request's ASGI channel, which ends with ``http.disconnect`` once the
client is gone (after the body, the server sends nothing else on it). The work is then
cancelled: a job still queued for the worker leaves the queue (server/api/turns.py skips it),
a job already in the worker finishes there, and nothing after it starts.
"""

from __future__ import annotations

import asyncio
from collections.abc import Coroutine
from typing import Any, TypeVar

from fastapi import Request

T = TypeVar("T")

# nginx's "client closed request": nobody reads it, the access log shows what happened.
CLIENT_GONE_STATUS = 499


class ClientGone(Exception):
    """The client closed its connection before the answer was ready."""


async def _hung_up(request: Request) -> None:
    while (await request.receive())["type"] != "http.disconnect":
        continue


async def unless_disconnected(request: Request, work: Coroutine[Any, Any, T]) -> T:
    """``await work``, cancelled when the client disconnects first (then ClientGone)."""
    task = asyncio.ensure_future(work)
    watcher = asyncio.ensure_future(_hung_up(request))
    try:
        await asyncio.wait({task, watcher}, return_when=asyncio.FIRST_COMPLETED)
    except BaseException:  # this handler itself was cancelled (the server is stopping)
        task.cancel()
        watcher.cancel()
        raise
    watcher.cancel()
    if task.done():
        return task.result()
    task.cancel()
    await asyncio.wait({task})  # until it has left the queue, or its job in hand has ended
    if not task.cancelled():
        task.exception()  # retrieved: an error after the hang-up is nobody's to see
    raise ClientGone
