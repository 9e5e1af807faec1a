"""Where render workers come from: multiprocessing's fork server, with the render core loaded.

Workers are never forked from the web process (moderngl hangs after fork, moderngl#414, and
the web process must stay free of GL). The fork server is a fresh interpreter that imports the
render core once (``preload``: every module a worker needs, no GL context) and forks each
worker from itself. So a worker starts in tens of milliseconds instead of the second its
imports take on this machine, and the active worker and the warm spare share those modules'
pages with the fork server instead of holding a copy each (bench/README.md).
"""

from __future__ import annotations

import multiprocessing as mp
from multiprocessing import forkserver

CONTEXT = mp.get_context("forkserver")
CONTEXT.set_forkserver_preload(["server.worker.preload"])


def start_fork_server() -> None:
    """Start the fork server now (it is otherwise started by the first worker), so that its
    imports run beside the caller's: ``toonlab serve`` calls this before its own imports."""
    forkserver.ensure_running()
