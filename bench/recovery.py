"""Recovery: how long the first job after the active worker dies takes, with the spare taking
over, against a job on a healthy worker. Kills the active worker (SIGKILL, as the deadline
does), then times a 64x64 render through the pool; repeats, alternating with healthy jobs.
Run: .venv/bin/python bench/recovery.py [--rounds 10]
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server.config import get_settings  # noqa: E402
from server.worker.pool import WorkerPool  # noqa: E402
from server.worker.protocol import WorkerConfig, render_job  # noqa: E402

JOB = render_job({"size": [64, 64]})


def timed(pool: WorkerPool) -> float:
    start = time.perf_counter()
    assert pool.call(JOB)["ok"]
    return (time.perf_counter() - start) * 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=10)
    args = parser.parse_args()
    pool = WorkerPool(WorkerConfig.from_settings(get_settings()), deadline=30)
    pool.start()
    healthy, after_kill = [], []
    try:
        for _ in range(args.rounds):
            timed(pool)  # the spare is made after an answer
            if pool._spare_thread is not None:  # wait for it: this measures a ready spare
                pool._spare_thread.join(60)
            healthy.append(timed(pool))
            os.kill(pool.active_pid or 0, signal.SIGKILL)
            time.sleep(0.05)
            after_kill.append(timed(pool))
    finally:
        pool.close()
    print(f"healthy worker: {statistics.median(healthy):.0f} ms (64x64 job)")
    print(
        f"first job after the active worker was killed: {statistics.median(after_kill):.0f} ms "
        f"(range {min(after_kill):.0f}-{max(after_kill):.0f}, {args.rounds} kills)"
    )


if __name__ == "__main__":
    main()
