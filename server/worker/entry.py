"""What a worker process runs first: the one name the web process hands to multiprocessing.

The parent pickles a process's target by reference, so it must import the target's module;
naming ``process.worker_main`` there would load the whole render core (moderngl, the mesh
loader, every pass) into the web process, which never renders. This module imports nothing;
the worker has the render core from the fork server (fork_server.py).
"""

from __future__ import annotations

from multiprocessing.connection import Connection
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .protocol import WorkerConfig


def worker_entry(
    conn: Connection, config: WorkerConfig, environ: dict[str, str], dormant: bool = False
) -> None:
    """``environ``: the parent's environment when it asked for this worker. A forked process
    has the fork server's, as it was when that started; what Mesa, EGL and llvmpipe read
    (``LP_NUM_THREADS``, ``MESA_*``, ``GALLIUM_DRIVER``, …) must be the parent's now, and none
    of them has been read yet: the fork server never loads GL."""
    import os

    os.environ.clear()
    os.environ.update(environ)
    from .process import worker_main

    worker_main(conn, config, dormant)
