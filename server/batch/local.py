"""The local backend: jobs one after another on this machine's render worker (WorkerPool),
with its deadline per job and its kill-and-replace rule."""

from __future__ import annotations

import socket
import time
from typing import Any

from ..config import Settings
from ..worker.pool import WorkerPool
from ..worker.protocol import WorkerConfig, WorkerError
from .jobs import Job, Result, failed
from .progress import Progress


class LocalBackend:
    name = "local"

    def __init__(self, settings: Settings, deadline: float | None = None) -> None:
        self.deadline = deadline if deadline is not None else settings.job_deadline_s
        self.pool = WorkerPool(
            WorkerConfig.from_settings(settings),
            deadline=self.deadline,
            start_timeout=settings.worker_start_timeout_s,
            keep_spare=False,
        )
        self.pool.start()
        gl = self.pool.gl_info
        self.renderer = f"{gl['renderer']} | {gl['version']}"
        self.node = socket.gethostname()

    def describe(self) -> dict[str, Any]:
        return {"backend": self.name, "workers": 1, "nodes": {self.node: [self.renderer]}}

    def run_one(self, job: Job) -> Result:
        start = time.perf_counter()
        where = {"node": self.node, "renderer": self.renderer}
        try:
            reply = self.pool.call(job.request, job.deadline)
        except WorkerError as exc:
            result = failed(job, exc, **where)
        else:
            result = Result(
                job.index,
                job.label,
                200,
                reply.get("png"),
                render_ms=reply.get("render_ms", 0.0),
                **where,
            )
        result.seconds = time.perf_counter() - start
        return result

    def run(self, jobs: list[Job], progress: Progress | None = None) -> list[Result]:
        results = []
        for job in jobs:
            result = self.run_one(job)
            results.append(result)
            if progress is not None:
                progress.update(result.ok, job.label)
        return results

    def close(self) -> None:
        self.pool.close()
