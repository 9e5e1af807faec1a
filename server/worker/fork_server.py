"""Where render workers come from: multiprocessing's fork server, with the render core loaded.

Workers are never forked from the web process (moderngl hangs after fork, moderngl#414, and
the web process must stay free of GL). The fork server imports the render core once
(``preload``: every module a worker needs, no GL context) and forks each worker from itself.
So a worker starts in tens of milliseconds instead of the second its imports take on this
machine, and the active worker and the warm spare share those modules' pages with the fork
server instead of holding a copy each (bench/README.md).

Two ways to start it. By default (the CLI's batch commands, the tests) multiprocessing spawns
it as a fresh interpreter. ``toonlab serve`` instead forks it from itself
(``fork_fork_server``), once the models both sides need are built (``SHARED``: the preset and
its techniques, the settings; pydantic builds them in ~150-250 ms) and before the process has
a thread, a socket or GL: the fork server inherits them instead of building them a second
time beside the web side's imports, on the same two cores (its CPU to the first frame 435 ->
150 ms, launch -> first frame 913 -> 812 ms; bench/README.md). It then runs
multiprocessing's own fork server loop, so workers, their pipes and the resource tracker are
exactly as with a spawned one. That path reads five private names of
``multiprocessing.forkserver``; where they are not as this module knows them (another Python),
it spawns instead.
"""

from __future__ import annotations

import gc
import importlib
import inspect
import multiprocessing as mp
import os
import socket
import sys
import threading
from multiprocessing import connection, forkserver, resource_tracker, util

from ..start_marks import mark

CONTEXT = mp.get_context("forkserver")
PRELOAD = ["server.worker.preload"]
CONTEXT.set_forkserver_preload(PRELOAD)

# What the web process imports anyway and a worker needs: built here once, inherited.
SHARED = ("server.config", "server.preset")

# multiprocessing.forkserver.main's parameters as 3.11-3.13 have them.
_MAIN_PARAMS = ("listener_fd", "alive_r", "preload", "main_path", "sys_path")
_STATE = ("_forkserver_address", "_forkserver_alive_fd", "_forkserver_pid", "_lock")


def start_fork_server() -> None:
    """Start the fork server now (it is otherwise started by the first worker), so that its
    imports run beside the caller's: ``toonlab serve`` calls this before its own imports."""
    if not fork_fork_server():
        forkserver.ensure_running()


def _can_fork() -> bool:
    """Whether multiprocessing.forkserver is the one this module knows how to start by fork:
    3.11-3.13's (3.14's main takes an authentication key and the parent's argv; there, and
    anywhere else, the fork server is spawned)."""
    server = getattr(forkserver, "_forkserver", None)
    if server is None or not all(hasattr(server, name) for name in _STATE):
        return False
    try:
        return tuple(inspect.signature(forkserver.main).parameters) == _MAIN_PARAMS
    except (TypeError, ValueError):
        return False


def fork_fork_server() -> bool:
    """Fork multiprocessing's fork server from this process, after importing ``SHARED``.
    False (nothing started) where it cannot: another Python's forkserver, a thread already
    running (a fork would copy its locks mid-use), one already started, or the fork refused."""
    server = forkserver._forkserver
    if not _can_fork() or threading.active_count() > 1 or server._forkserver_pid is not None:
        return False
    for name in SHARED:
        importlib.import_module(name)
    mark("web: shared models built, fork server forked")
    resource_tracker.ensure_running()  # spawned, as multiprocessing does; its fd is passed on
    with socket.socket(socket.AF_UNIX) as listener:
        address = connection.arbitrary_address("AF_UNIX")
        listener.bind(address)
        if not util.is_abstract_socket_namespace(address):
            os.chmod(address, 0o600)
        listener.listen()
        alive_r, alive_w = os.pipe()
        # What both will keep, moved out of the collector's sight: neither process's collections
        # then write to (and so copy) the pages they share.
        gc.freeze()
        sys.stdout.flush()  # nothing buffered is written twice
        sys.stderr.flush()
        try:
            pid = os.fork()
        except OSError:  # out of processes or memory: the caller spawns one (or reports why)
            os.close(alive_r)
            os.close(alive_w)
            return False
        if pid == 0:  # the fork server
            _run_fork_server(listener.fileno(), alive_r, alive_w)
        os.close(alive_r)
    server._forkserver_address = address
    server._forkserver_alive_fd = alive_w
    server._forkserver_pid = pid
    return True


def _run_fork_server(listener_fd: int, alive_r: int, alive_w: int) -> None:
    """The child: multiprocessing's fork server loop, then exit (never returns)."""
    code = 1
    try:
        # Only the web process holds the write end of "alive": the fork server must see it
        # close when the web process dies, and exits then. Nor does it write to the resource
        # tracker (its workers are passed that fd with each fork request).
        os.close(alive_w)
        tracker = resource_tracker._resource_tracker
        if getattr(tracker, "_fd", None) is not None:
            os.close(tracker._fd)
            tracker._fd = None
        forkserver.main(listener_fd, alive_r, PRELOAD)
        code = 0
    except SystemExit as exc:  # main's way out once "alive" is closed
        code = exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 1
    except BaseException:
        sys.excepthook(*sys.exc_info())
    finally:
        sys.stderr.flush()
        os._exit(code)
