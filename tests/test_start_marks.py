"""The start marks bench/cold_start.py reads (server/start_marks.py): nothing written unless
TOONLAB_START_MARKS names a file; then one line a mark, from whichever process made it."""

from __future__ import annotations

import os
import time

from server.start_marks import ENV, mark
from server.worker.pool import WorkerPool
from server.worker.protocol import WorkerConfig, render_job

from .conftest import make_settings


def read_marks(path) -> list[tuple[float, float, int, str]]:  # noqa: ANN001
    out = []
    for line in path.read_text().splitlines():
        wall, cpu, pid, label = line.split(" ", 3)
        out.append((float(wall), float(cpu), int(pid), label))
    return out


def test_a_mark_is_written_only_where_the_variable_names_a_file(tmp_path, monkeypatch):
    path = tmp_path / "marks.txt"
    monkeypatch.delenv(ENV, raising=False)
    mark("unset")
    assert not path.exists()
    monkeypatch.setenv(ENV, str(path))
    before = time.time()
    cpu_before = time.process_time() * 1000
    mark("first step")
    mark("second: with spaces")
    marks = read_marks(path)
    assert [m[3] for m in marks] == ["first step", "second: with spaces"]
    assert all(m[2] == os.getpid() for m in marks)
    assert before <= marks[0][0] <= marks[1][0] <= time.time()
    assert cpu_before - 0.1 <= marks[0][1] <= marks[1][1] <= time.process_time() * 1000 + 0.1


def test_a_worker_marks_its_context_and_its_first_two_jobs(tmp_path, monkeypatch):
    path = tmp_path / "marks.txt"
    monkeypatch.setenv(ENV, str(path))  # a worker gets the parent's environment at its start
    job = render_job({"size": [32, 32]})
    pool = WorkerPool(
        WorkerConfig.from_settings(make_settings(tmp_path)),
        deadline=10.0,
        keep_spare=False,
        warm_job=job,
    )
    pool.launch()
    pool.start()
    try:
        for _ in range(2):
            assert pool.call(job)["ok"]
        worker = pool.active_pid
    finally:
        pool.close()
    ours = [m for m in read_marks(path) if m[2] == worker]
    # The warm-up job, then the first one asked for; the third is not marked (a mark is
    # written before the job's reply, so the parent's close comes after it).
    assert [m[3] for m in ours] == [
        "worker: context ready",
        "worker: job 1 done",
        "worker: job 2 done",
    ]
    assert ours[0][0] <= ours[1][0] <= ours[2][0]
