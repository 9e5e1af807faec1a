"""The Ray backend on a local Ray of two CPUs: a sweep byte-identical to the local backend, a
regression through the command, the deadline's kill-and-replace, and a lost actor's retry."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import pytest

from server.batch.jobs import Job
from server.batch.sweep import make_cells, parse_cli_axis
from server.preset import Preset
from server.worker.protocol import render_job

from .conftest import PRESETS, make_settings
from .worker_jobs import with_test_jobs

ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def settings(tmp_path_factory):
    return make_settings(tmp_path_factory.mktemp("ray"))


def _sweep_jobs() -> list[Job]:
    doc = json.loads((PRESETS / "cel-two-tone-teapot.json").read_text())
    base = Preset.model_validate({**doc, "size": [48, 40]}).model_dump(mode="json")
    axes = [
        parse_cli_axis(base, "material.params.threshold=0.3:0.7:2", 0),
        parse_cli_axis(base, 'material.params.lit_color=["#ffffff","#ff8080"]', 1),
    ]
    return [Job(c.index, " ".join(c.labels), render_job(c.preset)) for c in make_cells(base, axes)]


def test_a_sweep_on_ray_is_byte_identical_to_the_local_backend(ray_cluster, settings):
    from server.batch.local import LocalBackend
    from server.batch.progress import Progress
    from server.batch.ray_backend import RayBackend

    jobs = _sweep_jobs()
    local = LocalBackend(settings)
    try:
        expected = local.run(jobs)
    finally:
        local.close()
    backend = RayBackend(settings)
    try:
        assert backend.describe()["workers"] == 2  # one CPU actor per CPU
        progress = Progress(len(jobs), stream=open(os.devnull, "w"))  # noqa: SIM115
        got = backend.run(jobs, progress)
    finally:
        backend.close()
    assert [r.index for r in got] == [0, 1, 2, 3]
    assert [r.status for r in got] == [200] * 4
    assert all(g.png == e.png for g, e in zip(got, expected, strict=True))
    assert len({e.png for e in expected}) == 4  # four different images, not one
    assert (progress.done, progress.failed) == (4, 0)
    assert all(r.node and r.renderer == expected[0].renderer for r in got)


def test_regress_on_ray_reports_node_and_renderer(ray_cluster, tmp_path):
    from server.cli import main

    names = ["cel-two-tone-teapot", "ink-sobel-part"]
    record, junit = tmp_path / "r.json", tmp_path / "r.xml"
    code = main(
        ["regress", "--backend", "ray", "--report", str(tmp_path / "rep"),
         "--json", str(record), "--junit", str(junit)]
        + [arg for n in names for arg in ("--preset", n)]
    )  # fmt: skip
    assert code == 0
    rows = json.loads(record.read_text())["presets"]
    assert sorted(r["name"] for r in rows) == names
    for row in rows:
        assert row["status"] == "passed"
        assert "/" in row["node"]  # host/Ray node id
        assert " | " in row["renderer"]  # GL_RENDERER | version
    xml = junit.read_text()
    assert 'name="node"' in xml and 'name="renderer"' in xml


@pytest.fixture
def with_jobs_of_the_tests(monkeypatch):
    """Actors that also answer the tests' jobs (tests/worker_jobs.py): the backend takes its
    worker config from the settings."""
    from server.worker.protocol import WorkerConfig

    made = WorkerConfig.from_settings
    monkeypatch.setattr(WorkerConfig, "from_settings", lambda s: with_test_jobs(made(s)))


def _sleep(seconds: float, index: int, deadline: float | None = None) -> Job:
    return Job(index, f"sleep {index}", {"op": "sleep", "seconds": seconds}, deadline)


def test_an_actor_past_its_deadline_is_replaced_and_the_batch_goes_on(
    ray_cluster, settings, with_jobs_of_the_tests
):
    from server.batch.ray_backend import RayBackend

    backend = RayBackend(settings, actors=1)
    try:
        before = backend.slots[0].info["pid"]
        job = _sweep_jobs()[0]
        results = backend.run([_sleep(30, 0, deadline=0.5), Job(1, "after", job.request)])
        after = backend.slots[0].info["pid"]
    finally:
        backend.close()
    assert results[0].status == 504 and results[0].kind == "timeout"
    assert "deadline" in results[0].message
    assert results[1].status == 200 and results[1].png
    assert after != before


def test_a_job_whose_actor_dies_is_retried_elsewhere_and_the_result_says_so(
    ray_cluster, settings, with_jobs_of_the_tests
):
    from server.batch.ray_backend import RayBackend

    backend = RayBackend(settings, actors=2)
    try:
        victim = backend.slots[-1]  # the first job goes to the last idle actor
        lost_node = victim.info["node"]
        killer = threading.Timer(1.0, os.kill, (victim.info["pid"], signal.SIGKILL))
        killer.start()
        start = time.perf_counter()
        results = backend.run([_sleep(3, 0, deadline=20), _sleep(0.1, 1, deadline=20)])
        killer.join()
    finally:
        backend.close()
    assert time.perf_counter() - start < 20
    assert [r.status for r in results] == [200, 200]
    assert results[0].retried_on == [lost_node] and results[1].retried_on == []
    assert backend.lost == [lost_node]


def test_animation_frames_on_ray_match_the_local_backend(ray_cluster, tmp_path):
    from server.cli import main

    ripple = str(PRESETS / "post-ripple-artefact.json")
    args = ["render", ripple, "--size", "32x32", "--frames", "3", "--fps", "10"]
    assert main([*args, "--backend", "ray", "-o", f"{tmp_path / 'ray'}/"]) == 0
    assert main([*args, "-o", f"{tmp_path / 'local'}/"]) == 0
    names = sorted(p.name for p in (tmp_path / "ray").iterdir())
    assert len(names) == 3
    for name in names:
        assert (tmp_path / "ray" / name).read_bytes() == (tmp_path / "local" / name).read_bytes()
