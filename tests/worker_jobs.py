"""Jobs the tests add to a render worker (WorkerConfig.job_modules): ``sleep``, a job that takes
a known time, for deadlines, retries and start timeouts; ``bytes``, a reply of a known size;
``gc``, the collector's state; ``exit``, a job that kills its worker."""

from __future__ import annotations

import os
import time
from dataclasses import replace
from typing import Any

from server.worker.process import JOBS
from server.worker.protocol import WorkerConfig

MODULE = __name__


def sleep_job(renderer: Any, job: dict[str, Any], config: Any) -> dict[str, Any]:
    time.sleep(float(job.get("seconds", 0)))
    return {"ok": True}


def bytes_job(renderer: Any, job: dict[str, Any], config: Any) -> dict[str, Any]:
    """``size`` bytes of a known pattern: a reply as large as a big PNG."""
    return {"ok": True, "data": bytes(range(256)) * (int(job["size"]) // 256)}


def gc_job(renderer: Any, job: dict[str, Any], config: Any) -> dict[str, Any]:
    """The collector's state in the worker, as it inherited it from the fork server."""
    import gc

    return {"ok": True, "enabled": gc.isenabled(), "frozen": gc.get_freeze_count()}


def exit_job(renderer: Any, job: dict[str, Any], config: Any) -> dict[str, Any]:
    """The worker dies during the job, every time (a job that crashes whichever worker runs it)."""
    os._exit(int(job.get("code", 3)))


JOBS["sleep"] = sleep_job
JOBS["exit"] = exit_job
JOBS["gc"] = gc_job
JOBS["bytes"] = bytes_job


def with_test_jobs(config: WorkerConfig) -> WorkerConfig:
    """``config`` for a worker that also answers the jobs above."""
    return replace(config, job_modules=(*config.job_modules, MODULE))
