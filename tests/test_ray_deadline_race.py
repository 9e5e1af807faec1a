"""RayBackend.run's deadline rule against a fake Ray (no cluster): a job whose reply is ready is
done, however long an actor replacement blocked the loop. Before the fix, replacing the actor of
a runaway job (its start-up: a process, imports, an EGL context) let two finished jobs' wall
time since submission pass the deadline; one was collected, the other failed as 504 and its
healthy actor killed."""

from __future__ import annotations

import time
import types

from server.batch.jobs import Job
from server.batch.ray_backend import RayBackend, _Slot

DEADLINE = 1.0
ACTOR_START = 0.6


class Ref:
    def __init__(self, seconds: float) -> None:
        self.ready_at = time.perf_counter() + seconds


class Actor:
    def __init__(self) -> None:
        self.run = types.SimpleNamespace(remote=lambda request: Ref(request["seconds"]))


def wait(refs, num_returns=1, timeout=None):  # noqa: ANN001, ANN201  (ray.wait's contract)
    end = time.perf_counter() + (timeout or 0)
    while True:
        ready = [r for r in refs if r.ready_at <= time.perf_counter()][:num_returns]
        if ready or time.perf_counter() >= end:
            return ready, [r for r in refs if r not in ready]
        time.sleep(0.002)


class RayActorError(Exception):
    pass


def fake_backend() -> RayBackend:
    backend = object.__new__(RayBackend)
    backend.ray = types.SimpleNamespace(
        wait=wait,
        get=lambda ref: {"ok": True, "png": b"png", "render_ms": 1.0},
        kill=lambda *args, **kwargs: None,
        exceptions=types.SimpleNamespace(RayActorError=RayActorError),
    )
    backend.deadline, backend.lost = DEADLINE, []
    backend.slots = [_Slot(Actor(), {"node": f"n{i}", "renderer": "fake"}) for i in range(3)]

    def start_actor() -> _Slot:
        time.sleep(ACTOR_START)
        return _Slot(Actor(), {"node": "new", "renderer": "fake"})

    backend._start_actor = start_actor  # type: ignore[method-assign]
    return backend


def test_jobs_that_finished_in_time_are_not_failed_by_a_replacement() -> None:
    jobs = [
        Job(0, "runaway", {"seconds": 1e9}),
        Job(1, "short", {"seconds": 0.5}),
        Job(2, "short", {"seconds": 0.5}),
        Job(3, "just in time", {"seconds": 0.9}),
        Job(4, "just in time", {"seconds": 0.9}),
    ]
    results = fake_backend().run(jobs)
    assert [(r.label, r.status) for r in results] == [
        ("runaway", 504),
        ("short", 200),
        ("short", 200),
        ("just in time", 200),
        ("just in time", 200),
    ]
