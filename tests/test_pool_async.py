"""The pool's event-loop path (WorkerPool.call_async): the job down the active worker's pipe
and its reply awaited there, no thread, with the thread path's deadline, retry and errors."""

from __future__ import annotations

import asyncio
import os
import signal
import threading
from collections.abc import Iterator

import pytest

from server.worker import pool as pool_module
from server.worker.pool import WorkerPool
from server.worker.protocol import (
    RAW_MIN_BYTES,
    WorkerConfig,
    WorkerCrashed,
    WorkerError,
    WorkerTimeout,
)

from .conftest import make_settings
from .helpers import run_async
from .worker_jobs import with_test_jobs


@pytest.fixture
def pool(tmp_path) -> Iterator[WorkerPool]:  # noqa: ANN001
    config = with_test_jobs(WorkerConfig.from_settings(make_settings(tmp_path)))
    started = WorkerPool(config, deadline=1, keep_spare=False)
    started.start()
    try:
        yield started
    finally:
        started.close()


def counting_threads(monkeypatch) -> list[object]:  # noqa: ANN001
    """Each function the pool module hands to a thread (asyncio.to_thread)."""
    handed: list[object] = []
    real = asyncio.to_thread

    async def to_thread(func, /, *args, **kwargs):  # noqa: ANN001, ANN202
        handed.append(func)
        return await real(func, *args, **kwargs)

    monkeypatch.setattr(pool_module.asyncio, "to_thread", to_thread)
    return handed


def test_a_job_on_the_active_worker_takes_no_thread(pool, monkeypatch):
    handed = counting_threads(monkeypatch)

    async def main() -> list[dict]:
        return [await pool.call_async({"op": "render", "preset": {"size": [32, 32]}}) for _ in "ab"]

    replies = run_async(main)
    assert all(r["ok"] and r["png"].startswith(b"\x89PNG") for r in replies)
    assert handed == []
    assert replies[0]["job_ms"] > 0


def test_a_large_reply_is_read_whole_and_its_payload_in_a_thread(pool, monkeypatch):
    handed = counting_threads(monkeypatch)
    size = 2 * RAW_MIN_BYTES
    reply = run_async(lambda: pool.call_async({"op": "bytes", "size": size}))
    assert reply["data"] == bytes(range(256)) * (size // 256)
    assert len(handed) == 1  # the megabytes, not the loop


def test_past_the_deadline_the_worker_is_replaced_and_the_next_job_answered(pool):
    victim = pool.active_pid
    with pytest.raises(WorkerTimeout, match="1 s deadline"):
        run_async(lambda: pool.call_async({"op": "sleep", "seconds": 5}))
    assert pool.replacements == 1
    assert run_async(lambda: pool.call_async({"op": "gl"}))["gl"]["renderer"]
    assert pool.active_pid != victim


def test_a_worker_killed_from_outside_is_replaced_and_the_job_retried(pool):
    victim = pool.active_pid
    assert victim is not None
    os.kill(victim, signal.SIGKILL)  # the job may still be sent to it: the kill takes a moment
    reply = run_async(lambda: pool.call_async({"op": "gl"}))
    assert reply["gl"]["renderer"] and pool.active_pid != victim


def test_a_failed_job_raises_its_kind(pool):
    with pytest.raises(WorkerError) as info:
        run_async(lambda: pool.call_async({"op": "nonsense"}))
    assert info.value.kind == "bad_job"


def test_a_cancelled_caller_leaves_no_reply_for_the_next_job(pool):
    """The caller gives up while its job runs: the exchange still ends with its own reply, so
    the next job reads the next job's reply, not the stale one."""

    async def main() -> dict:
        first = asyncio.ensure_future(pool.call_async({"op": "sleep", "seconds": 0.3}))
        await asyncio.sleep(0.05)
        first.cancel()
        with pytest.raises(asyncio.CancelledError):
            await first
        return await pool.call_async({"op": "bytes", "size": 512})

    assert run_async(main)["data"] == bytes(range(256)) * 2


def test_while_the_pool_is_busy_in_a_thread_the_job_waits_its_turn_there(pool, monkeypatch):
    handed = counting_threads(monkeypatch)

    async def main() -> list[dict]:
        slow = asyncio.ensure_future(asyncio.to_thread(pool.call, {"op": "sleep", "seconds": 0.3}))
        await asyncio.sleep(0.05)  # the thread holds the pool now
        handed.clear()
        second = await pool.call_async({"op": "bytes", "size": 256})
        return [await slow, second]

    first, second = run_async(main)
    assert first["ok"] and second["data"] == bytes(range(256))
    assert handed == [pool.call]  # the second job went the thread's way, behind the first


def test_a_job_that_kills_two_workers_is_reported_as_the_thread_path_does(pool):
    """call() tries a job once more on a fresh worker after a crash, and reports the second
    crash: the loop path's crash counts as the first try, not as one before two more."""
    with pytest.raises(WorkerCrashed):
        run_async(lambda: pool.call_async({"op": "exit"}))
    assert pool.replacements == 2
    with pytest.raises(WorkerCrashed):
        pool.call({"op": "exit"})
    assert pool.replacements == 4


def test_a_job_carrying_megabytes_is_sent_from_a_thread(pool, monkeypatch):
    """An uploaded mesh (up to max_upload_bytes, 64 MiB) goes down the pipe as the worker reads
    it: written from the event loop, that would stall every stream and request meanwhile."""
    senders: list[bool] = []
    real = pool_module.send_message

    def send(conn, message):  # noqa: ANN001, ANN202
        senders.append(threading.current_thread() is threading.main_thread())
        real(conn, message)

    monkeypatch.setattr(pool_module, "send_message", send)
    job = {"op": "bytes", "size": 256, "data": bytes(4 * RAW_MIN_BYTES)}
    assert run_async(lambda: pool.call_async(job))["data"] == bytes(range(256))
    assert senders == [False]  # not the loop's thread (asyncio.run runs it on this one)
