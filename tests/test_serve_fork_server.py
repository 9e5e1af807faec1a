"""``toonlab serve`` forks the render workers' fork server from itself once the shared models
are built (server/worker/fork_server.py): it serves frames, never loads GL, goes away with the
web process, and the start falls back to a spawned one where it cannot fork."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import httpx
import pytest

from server.devserver import dev_server
from server.worker import fork_server

from .test_worker_start import maps_gl, parent_of


def cmdline(pid: int) -> bytes:
    return Path(f"/proc/{pid}/cmdline").read_bytes()


def gone(pid: int) -> bool:
    """Exited: no such process, or a zombie nobody has reaped yet."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return True
    return state in ("Z", "X")


def test_serve_forks_its_fork_server_and_it_goes_away_with_the_web_process(tmp_path):
    env = {
        "TOONLAB_UPLOADS_DIR": str(tmp_path / "uploads"),
        "TOONLAB_CACHE_DIR": str(tmp_path / "cache"),
    }
    with dev_server(env, tmp_path / "server.log") as dev:
        web = dev.process.pid
        frame = httpx.post(f"{dev.url}/api/render", json={"size": [32, 32]}, timeout=60)
        assert frame.status_code == 200 and frame.content.startswith(b"\x89PNG"), frame.text
        worker = httpx.get(f"{dev.url}/healthz", timeout=10).json()["worker_pid"]
        server = parent_of(worker)
        assert parent_of(server) == web
        # Forked from the web process, not spawned (a spawned one runs `python -c ...forkserver`).
        assert cmdline(server) == cmdline(web)
        assert maps_gl(worker) and not maps_gl(server) and not maps_gl(web)
        os.kill(web, signal.SIGKILL)  # no shutdown: only the closed pipes tell the others
        deadline = time.monotonic() + 30
        while not (gone(server) and gone(worker)) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert gone(worker), "the render worker outlived the web process"
        assert gone(server), "the fork server outlived the web process"


def test_the_fork_is_not_tried_where_multiprocessing_is_not_as_known(monkeypatch):
    assert fork_server._can_fork()  # this Python's forkserver is one it knows

    def main_314(listener_fd, alive_r, preload, main_path=None, sys_path=None, *, authkey_r=None):  # noqa: ANN001, ANN202
        """3.14's has more parameters (an authentication key, the parent's argv)."""

    monkeypatch.setattr(fork_server.forkserver, "main", main_314)
    assert not fork_server._can_fork()
    monkeypatch.undo()
    monkeypatch.delattr(fork_server.forkserver._forkserver, "_forkserver_alive_fd")
    assert not fork_server._can_fork()


def test_no_fork_while_another_thread_runs():
    """A fork copies every lock as it is at that instant; with a second thread running one may
    be held forever in the child. Then the fork server is spawned instead."""
    stop = threading.Event()
    other = threading.Thread(target=stop.wait, daemon=True)
    other.start()
    before = fork_server.forkserver._forkserver._forkserver_pid
    try:
        assert not fork_server.fork_fork_server()
        assert fork_server.forkserver._forkserver._forkserver_pid == before
    finally:
        stop.set()
        other.join()


@pytest.mark.parametrize("name", fork_server.SHARED)
def test_what_is_built_before_the_fork_loads_no_gl_and_starts_no_thread(name):
    """The modules imported before the fork are in both processes: none may load GL or start
    a thread (checked in a fresh interpreter, which imports them alone)."""
    import subprocess
    import sys

    code = (
        "import importlib, sys, threading; importlib.import_module(sys.argv[1]); "
        "maps = open('/proc/self/maps').read(); "
        "print(threading.active_count(), any(g in maps for g in ('libEGL', 'libGL', 'swrast')))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, name], capture_output=True, text=True, check=True
    )
    assert done.stdout.split() == ["1", "False"]


def test_a_refused_fork_leaves_nothing_open_and_the_fork_server_is_spawned():
    """os.fork failing (no processes or memory left) is not fatal: fork_fork_server says so,
    its pipes are closed, and start_fork_server spawns the fork server instead (checked in a
    fresh interpreter: no thread, no fork server yet, as toonlab serve starts)."""
    code = """
import os, sys
from multiprocessing import forkserver
from server.worker import fork_server
def refuse():
    raise BlockingIOError(11, "Resource temporarily unavailable")
os.fork = refuse
fork_server.fork_fork_server()  # the imports and the resource tracker, once
before = sorted(os.listdir("/proc/self/fd"))
forkserver._forkserver._forkserver_pid = None
print(fork_server.fork_fork_server(), sorted(os.listdir("/proc/self/fd")) == before)
fork_server.start_fork_server()  # os.fork still refused; spawning does not use it
pid = forkserver._forkserver._forkserver_pid
import time
mine = open("/proc/self/cmdline", "rb").read()
deadline = time.monotonic() + 30
while True:  # between its fork and its exec the child still shows this process's command line
    spawned = open(f"/proc/{pid}/cmdline", "rb").read()
    if spawned != mine or time.monotonic() > deadline:
        break
    time.sleep(0.01)
print(pid is not None, b"forkserver import main" in spawned and spawned != mine)
"""
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    assert done.stdout.split() == ["False", "True", "True", "True"], done.stderr
