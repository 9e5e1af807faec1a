"""Turns at the render worker: one at a time, the live stream ahead of queued requests, and a
cancelled caller neither loses the turn for others nor lets two jobs run at once."""

from __future__ import annotations

import asyncio
import threading
import time
from typing import Any

import pytest

from server.api.render_service import Busy, RenderService
from server.api.turns import INTERACTIVE, INTERACTIVE_STREAK, REQUEST, Turns

from .helpers import run_async


class Recorder:
    """Work that records when it starts and whether anything else was running then."""

    def __init__(self) -> None:
        self.started: list[str] = []
        self.running = 0
        self.overlapped = False
        self.gates: dict[str, asyncio.Event] = {}

    def job(self, name: str, gate: bool = False):  # noqa: ANN201
        if gate:
            self.gates[name] = asyncio.Event()

        async def work() -> str:
            self.started.append(name)
            self.running += 1
            self.overlapped |= self.running > 1
            try:
                if name in self.gates:
                    await self.gates[name].wait()
                else:
                    await asyncio.sleep(0.001)
            finally:
                self.running -= 1
            return name

        return work


async def settle() -> None:
    for _ in range(5):
        await asyncio.sleep(0)


def test_interactive_jobs_overtake_queued_requests_and_requests_keep_their_order() -> None:
    async def main() -> list[Any]:
        turns, rec = Turns(), Recorder()
        first = asyncio.create_task(turns.run(REQUEST, rec.job("busy", gate=True)))
        await settle()
        queued = [asyncio.create_task(turns.run(REQUEST, rec.job(f"thumb{i}"))) for i in range(3)]
        await settle()
        live = asyncio.create_task(turns.run(INTERACTIVE, rec.job("live")))
        await settle()
        assert turns.waiting == 4
        rec.gates["busy"].set()
        results = await asyncio.gather(first, *queued, live)
        assert not rec.overlapped
        assert turns.waiting == 0
        return [rec.started, results]

    started, results = run_async(main)
    assert started == ["busy", "live", "thumb0", "thumb1", "thumb2"]
    assert results == ["busy", "thumb0", "thumb1", "thumb2", "live"]


def test_a_caller_cancelled_while_waiting_is_skipped() -> None:
    async def main() -> list[str]:
        turns, rec = Turns(), Recorder()
        first = asyncio.create_task(turns.run(REQUEST, rec.job("busy", gate=True)))
        await settle()
        gone = asyncio.create_task(turns.run(REQUEST, rec.job("gone")))
        after = asyncio.create_task(turns.run(REQUEST, rec.job("after")))
        await settle()
        gone.cancel()
        await settle()
        rec.gates["busy"].set()
        await asyncio.gather(first, after)
        with pytest.raises(asyncio.CancelledError):
            await gone
        # Nothing holds the turn now: a new job starts at once.
        await asyncio.wait_for(turns.run(REQUEST, rec.job("next")), 1)
        return rec.started

    assert run_async(main) == ["busy", "after", "next"]


def test_a_caller_cancelled_while_its_job_runs_keeps_the_turn_until_the_job_ends() -> None:
    async def main() -> None:
        turns, rec = Turns(), Recorder()
        running = asyncio.create_task(turns.run(REQUEST, rec.job("running", gate=True)))
        await settle()
        running.cancel()  # the client went away; its job (a thread, really) goes on
        await settle()
        nxt = asyncio.create_task(turns.run(REQUEST, rec.job("next")))
        await settle()
        assert rec.started == ["running"]  # the next one waits: two jobs never run at once
        rec.gates["running"].set()
        await asyncio.wait_for(nxt, 1)
        assert not rec.overlapped

    run_async(main)


def test_a_request_is_not_starved_by_a_stream_of_interactive_jobs() -> None:
    async def main() -> list[str]:
        turns, rec = Turns(), Recorder()
        first = asyncio.create_task(turns.run(REQUEST, rec.job("busy", gate=True)))
        await settle()
        request = asyncio.create_task(turns.run(REQUEST, rec.job("request")))
        live = [asyncio.create_task(turns.run(INTERACTIVE, rec.job(f"live{i}"))) for i in range(8)]
        await settle()
        rec.gates["busy"].set()
        await asyncio.gather(first, request, *live)
        return rec.started

    started = run_async(main)
    assert started.index("request") == 1 + INTERACTIVE_STREAK
    assert started[1 : 1 + INTERACTIVE_STREAK] == [f"live{i}" for i in range(INTERACTIVE_STREAK)]


def test_a_caller_cancelled_just_as_it_is_handed_the_turn_passes_it_on() -> None:
    async def main() -> list[str]:
        turns, rec = Turns(), Recorder()
        await turns._acquire(REQUEST)  # this test holds the turn by hand
        handed = asyncio.create_task(turns.run(REQUEST, rec.job("handed")))
        after = asyncio.create_task(turns.run(REQUEST, rec.job("after")))
        await settle()
        turns._release()  # the turn goes to `handed`, which has not resumed yet...
        handed.cancel()  # ...and is cancelled before it can
        await asyncio.wait_for(after, 1)
        with pytest.raises(asyncio.CancelledError):
            await handed
        return rec.started

    assert run_async(main) == ["after"]


class SlowPool:
    """A stand-in for the worker pool: each call holds the worker for a while (in a thread)."""

    def __init__(self, hold_s: float) -> None:
        self.hold_s = hold_s
        self.calls: list[str] = []
        self.lock = threading.Lock()

    def call(self, job: dict[str, Any], deadline: float | None = None) -> dict[str, Any]:
        with self.lock:
            self.calls.append(job["name"])
            time.sleep(self.hold_s)
            return {"ok": True, "name": job["name"]}


def test_service_caps_queued_requests_with_busy_but_never_the_stream(tmp_path) -> None:
    async def main() -> tuple[list[Any], list[str]]:
        pool = SlowPool(0.05)
        service = RenderService(pool, tmp_path, max_waiting=2)  # type: ignore[arg-type]
        tasks = [
            asyncio.create_task(service.call({"name": f"r{i}"})) for i in range(4)
        ]  # r0 runs, r1 and r2 wait, r3 is one too many
        await settle()
        live = asyncio.create_task(service.call({"name": "live"}, interactive=True))
        results = await asyncio.gather(*tasks, live, return_exceptions=True)
        return results, pool.calls

    results, calls = run_async(main)
    assert isinstance(results[3], Busy) and "already waiting" in str(results[3].detail)
    assert [r["name"] for r in results[:3]] == ["r0", "r1", "r2"]
    assert results[4]["name"] == "live"
    assert calls == ["r0", "live", "r1", "r2"]
