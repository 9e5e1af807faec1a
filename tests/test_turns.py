"""Turns at the render worker: one at a time, the live stream ahead of queued requests, and a
cancelled caller neither loses the turn for others nor lets two jobs run at once."""

from __future__ import annotations

import asyncio
import threading
import time
from typing import Any

import pytest

from server.api.render_service import Busy, RenderArgs, RenderService
from server.api.turns import INTERACTIVE, INTERACTIVE_STREAK, REQUEST, Turns

from .helpers import CallsInAThread, preset, run_async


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
        assert (turns.waiting, turns.requests_waiting) == (4, 3)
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


class SlowPool(CallsInAThread):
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


def test_queued_stream_jobs_do_not_count_against_the_request_cap(tmp_path) -> None:
    """24 streams each waiting with a job, more than the cap: requests still queue up to the
    cap (the cap counts requests only), and the one past it is the only Busy."""

    async def main() -> tuple[list[Any], int]:
        pool = SlowPool(0.01)
        service = RenderService(pool, tmp_path, max_waiting=2)  # type: ignore[arg-type]
        first = asyncio.create_task(service.call({"name": "r0"}))
        await settle()
        live = [
            asyncio.create_task(service.call({"name": f"live{i}"}, interactive=True))
            for i in range(24)
        ]
        await settle()
        requests = [asyncio.create_task(service.call({"name": f"r{i}"})) for i in (1, 2, 3)]
        await settle()
        waiting = service.turns.waiting
        results = await asyncio.gather(first, *live, *requests, return_exceptions=True)
        return results, waiting

    results, waiting = run_async(main)
    assert waiting == 26  # 24 streams and the two requests the cap lets in
    assert [r["name"] for r in results[:-1]] == ["r0", *(f"live{i}" for i in range(24)), "r1", "r2"]
    assert isinstance(results[-1], Busy) and "2 requests are already waiting" in results[-1].detail


class RenderPool(CallsInAThread):
    """A stand-in worker for render jobs: the first holds the worker until released."""

    def __init__(self) -> None:
        self.thresholds: list[float] = []
        self.release = threading.Event()

    def call(self, job: dict[str, Any], deadline: float | None = None) -> dict[str, Any]:
        if job.get("name") == "busy":
            self.release.wait(10)
            return {"name": "busy"}
        self.thresholds.append(job["preset"]["material"]["params"]["threshold"])
        return {"png": b"", "threshold": self.thresholds[-1]}


def test_render_newest_asks_what_to_render_when_its_turn_comes_and_goes_ahead(tmp_path) -> None:
    """The stream's render is decided at its turn, not when it queued (the newest state then),
    it goes ahead of requests queued before it, and nothing to render leaves the worker alone."""

    async def main() -> tuple[list[Any], list[float], list[str]]:
        pool = RenderPool()
        service = RenderService(pool, tmp_path)  # type: ignore[arg-type]
        newest = [RenderArgs(preset(material={"technique": "cel", "params": {"threshold": 0.1}}))]
        asked: list[str] = []

        def take() -> RenderArgs | None:
            asked.append("take")
            return newest.pop() if newest else None

        busy = asyncio.create_task(service.call({"name": "busy"}))
        await settle()
        request = asyncio.create_task(
            service.render(preset(material={"technique": "cel", "params": {"threshold": 0.9}}))
        )
        live = asyncio.create_task(service.render_newest(take))
        await settle()
        assert asked == []  # not while it waits
        newest[0] = RenderArgs(preset(material={"technique": "cel", "params": {"threshold": 0.4}}))
        pool.release.set()
        results = await asyncio.gather(busy, live, request)
        nothing = await service.render_newest(take)  # `take` has nothing: no worker call
        return [*results, nothing], pool.thresholds, asked

    results, thresholds, asked = run_async(main)
    assert thresholds == [0.4, 0.9]  # the newest state, ahead of the request queued first
    taken, reply = results[1]
    assert taken.preset.material.params.threshold == 0.4 and reply["threshold"] == 0.4
    assert results[3] is None and asked == ["take", "take"]
