"""How render workers start: forked from a fork server that has the render core but no
GL, the first one warmed with the default preset, the spare made after the first answer, and
what a worker has not imported until a job needs it."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from server.config import REPO_ROOT
from server.worker import pool as pool_module
from server.worker.pool import WorkerPool, server_pool
from server.worker.protocol import (
    RAW_KEYS,
    RAW_MIN_BYTES,
    WorkerConfig,
    recv_message,
    render_job,
    send_message,
    warm_job,
)

from .conftest import make_settings
from .worker_jobs import with_test_jobs

GL_LIBRARIES = ("libEGL", "libGL", "swrast_dri")


def parent_of(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])


def children_of(pid: int) -> set[int]:
    out: set[int] = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        out |= {int(c) for c in (task / "children").read_text().split()}
    return out


def maps_gl(pid: int) -> bool:
    maps = Path(f"/proc/{pid}/maps").read_text()
    return any(lib in maps for lib in GL_LIBRARIES)


@contextmanager
def started_pool(tmp_path: Path, **kwargs: Any) -> Iterator[WorkerPool]:
    """A pool on the test settings, started (its first worker ready), closed after."""
    pool = WorkerPool(WorkerConfig.from_settings(make_settings(tmp_path)), **kwargs)
    pool.start()
    try:
        yield pool
    finally:
        pool.close()


def test_workers_are_forked_by_a_fork_server_that_never_loads_gl(tmp_path, monkeypatch):
    monkeypatch.setattr(pool_module, "SPARE_DELAY_S", 0.0)
    with started_pool(tmp_path, deadline=10) as pool:
        assert pool.call({"op": "gl"})["gl"]["renderer"]
        active = pool.active_pid
        assert active is not None
        server = parent_of(active)
        assert server != os.getpid()
        cmdline = Path(f"/proc/{server}/cmdline").read_bytes()
        assert b"multiprocessing.forkserver" in cmdline
        assert maps_gl(active)  # the worker made its context
        assert not maps_gl(server)  # the process it was forked from never did
        assert pool._spare_thread is not None
        pool._spare_thread.join(30)
        assert pool._spare is not None and parent_of(pool._spare.pid) == server


def test_the_first_worker_renders_the_warm_preset_before_the_first_job(tmp_path):
    settings = make_settings(tmp_path)
    job = warm_job(settings)
    assert job is not None and job["preset"]["name"] == settings.warm_preset
    pool = server_pool(settings)
    pool.launch()
    pool.start()
    try:
        reply = pool.call(job)
        # Its programs were compiled, its mesh uploaded and its targets made by the warm-up.
        assert reply["built"] == {
            "programs_compiled": 0,
            "meshes_uploaded": 0,
            "textures_uploaded": 0,
            "framebuffers_created": 0,
        }
    finally:
        pool.close()


def test_no_warm_up_without_a_warm_preset(tmp_path):
    settings = make_settings(tmp_path, warm_preset="")
    assert warm_job(settings) is None
    assert warm_job(make_settings(tmp_path, warm_preset="no-such-preset")) is None
    pool = server_pool(settings)
    pool.launch()
    pool.start()
    try:
        reply = pool.call(render_job({"size": [32, 32]}))
        assert reply["built"]["programs_compiled"] > 0
    finally:
        pool.close()


def test_a_broken_warm_preset_still_starts_the_server(tmp_path):
    settings = make_settings(tmp_path)
    (settings.presets_dir / f"{settings.warm_preset}.json").write_text('{"size": "big"}')
    pool = server_pool(settings)
    pool.launch()
    pool.start()
    try:
        assert pool.call(render_job({"size": [32, 32]}))["ok"]
    finally:
        pool.close()


def test_the_spare_is_made_only_after_the_first_answer(tmp_path, monkeypatch):
    monkeypatch.setattr(pool_module, "SPARE_DELAY_S", 60.0)
    with started_pool(tmp_path, deadline=10) as pool:
        server = parent_of(pool.active_pid or 0)
        # The fork server is the test process's: other tests' pools have workers there too.
        others = children_of(server) - {pool.active_pid}
        time.sleep(0.5)
        assert pool._spare is None  # no spare yet, the first frame goes first
        assert children_of(server) - others == {pool.active_pid}
        pool.call({"op": "gl"})
        assert pool._spare_thread is not None
        pool._spare_thread.join(30)
        assert pool._spare is not None
        assert children_of(server) - others == {pool.active_pid, pool._spare.pid}


@pytest.mark.parametrize(
    ("module", "unwanted"),
    [
        # The web process: no render core at all (it would hold it for nothing).
        ("server.api.app", ("server.worker.process", "server.render.renderer", "moderngl")),
        # A worker: the mesh parser and the vector export's geometry library only on demand.
        ("server.worker.process", ("trimesh", "shapely")),
    ],
)
def test_what_a_process_does_not_import(module, unwanted):
    script = (
        f"import sys; sys.path.insert(0, {str(REPO_ROOT)!r}); import {module}; "
        f"print([m for m in {list(unwanted)!r} if m in sys.modules])"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=REPO_ROOT
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[]"


def test_byte_strings_cross_the_pipe_after_their_message_not_pickled_in_it():
    import multiprocessing as mp
    import threading

    a, b = mp.Pipe()
    png = bytes(range(256)) * 4000  # a megabyte: more than the pipe holds, so sent from a thread
    svg = png[: RAW_MIN_BYTES + 1]
    message = {"ok": True, "png": png, "svg": svg, "data": b"small", "width": 3}

    def send_twice() -> None:
        send_message(a, message)
        send_message(a, message)
        send_message(a, {"op": "gl", "png": b"\x89PNG small"})

    sender = threading.Thread(target=send_twice)
    sender.start()
    header = b.recv()  # what the pickle held: small byte strings stay in it
    assert header == {"ok": True, "width": 3, "data": b"small", RAW_KEYS: ["png", "svg"]}
    assert b.recv_bytes() == png and b.recv_bytes() == svg
    assert recv_message(b) == message
    # Nothing large: one plain message.
    assert b.recv() == {"op": "gl", "png": b"\x89PNG small"}
    sender.join()


def test_the_spare_is_dormant_until_it_takes_over(tmp_path, monkeypatch):
    """No GL context in the spare (most of a worker's memory), one as soon as it is active."""
    monkeypatch.setattr(pool_module, "SPARE_DELAY_S", 0.0)
    with started_pool(tmp_path, deadline=10) as pool:
        pool.call({"op": "gl"})
        assert pool._spare_thread is not None
        pool._spare_thread.join(30)
        spare = pool._spare
        assert spare is not None and spare.dormant and not maps_gl(spare.pid)
        first = pool.active_pid
        assert first is not None
        os.kill(first, 9)
        reply = pool.call(render_job({"size": [32, 32]}))
        assert reply["ok"] and reply["png"].startswith(b"\x89PNG")
        assert pool.active_pid == spare.pid and not spare.dormant and maps_gl(spare.pid)
        assert pool.gl_info["renderer"] == spare.gl["renderer"]


def rss_anon_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("RssAnon:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no RssAnon")


def test_an_idle_worker_gives_back_the_heap_it_keeps_between_frames(tmp_path):
    """Between frames a worker keeps freed heap (render/malloc_tuning.py: re-faulting it each
    frame doubled a draw's time); once idle it hands it back."""
    from server.worker.process import IDLE_TRIM_S

    with started_pool(tmp_path, deadline=30, keep_spare=False) as pool:
        # A 147 k-triangle torus: llvmpipe's vertex buffers are tens of MiB a frame.
        job = render_job(
            {"size": [512, 512], "scene": {"mesh": {"source": "builtin:torus", "detail": 192}}}
        )
        for _ in range(3):
            assert pool.call(job)["ok"]
        pid = pool.active_pid or 0
        busy = rss_anon_mib(pid)
        time.sleep(IDLE_TRIM_S + 1.0)
        idle = rss_anon_mib(pid)
        # Without the idle trim the two are equal to the page (seen: 104.7 and 104.7 MiB);
        # with it 35 MiB came back alone, 6.7 MiB beside the rest of the suite.
        assert busy - idle > 2.0, (busy, idle)
        assert pool.call(job)["ok"]  # and it renders on


def llvmpipe_threads(pid: int) -> int:
    tasks = Path(f"/proc/{pid}/task").iterdir()
    return sum((t / "comm").read_text().startswith("llvmpipe-") for t in tasks)


def test_a_worker_has_the_environment_of_the_moment_it_was_asked_for(tmp_path, monkeypatch):
    """Forked workers would otherwise have the fork server's environment from when it started:
    what llvmpipe and Mesa read must be the parent's now."""
    with started_pool(tmp_path, deadline=10, keep_spare=False):
        pass  # the fork server is up (it may have been already)
    monkeypatch.setenv("LP_NUM_THREADS", "3")
    with started_pool(tmp_path, deadline=10, keep_spare=False) as pool:
        assert llvmpipe_threads(pool.active_pid or 0) == 3


def render_workers() -> set[int]:
    import multiprocessing as mp

    return {p.pid for p in mp.active_children() if p.name == "toonlab-render" and p.pid}


def test_closing_during_the_warm_up_leaves_no_worker_behind(tmp_path):
    before = render_workers()
    pool = WorkerPool(
        with_test_jobs(WorkerConfig.from_settings(make_settings(tmp_path))),
        deadline=30,
        start_timeout=3,
        warm_job={"op": "sleep", "seconds": 4},  # past the start timeout
    )
    pool.launch()
    time.sleep(1.0)
    pool.close()
    time.sleep(0.5)
    assert pool._launched is None
    assert pool._launch_thread is not None and not pool._launch_thread.is_alive()
    assert render_workers() - before == set()


def test_a_message_may_not_carry_the_protocols_own_key():
    import multiprocessing as mp

    a, _ = mp.Pipe()
    with pytest.raises(ValueError, match="_raw"):
        send_message(a, {"op": "render", RAW_KEYS: ["png"]})


def test_a_worker_collects_garbage_and_never_traverses_what_it_inherited(tmp_path):
    """The fork server imports with the collector off, then freezes what it made and turns it
    back on (server/startup_gc.py): a worker collects, and the render core's objects are in
    the permanent generation, which no collection visits (nor writes to, copying the pages)."""
    pool = WorkerPool(with_test_jobs(WorkerConfig.from_settings(make_settings(tmp_path))))
    pool.start()
    try:
        reply = pool.call({"op": "gc"})
        assert reply["enabled"] is True
        assert reply["frozen"] > 50_000  # tracked containers: the models, numpy, the passes
    finally:
        pool.close()


def test_startup_gc_leaves_the_collector_on_with_the_imports_frozen():
    code = (
        "import gc; from server import startup_gc; startup_gc.pause(); "
        "assert not gc.isenabled(); import server.preset; startup_gc.settle(); "
        "print(gc.isenabled(), gc.get_freeze_count() > 10_000)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["True", "True"]
