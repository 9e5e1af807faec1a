"""Imported by the fork server (fork_server.py) before it forks any worker.

OpenBLAS gets one thread: numpy would otherwise start one per core at import, in every worker,
to sit beside llvmpipe's rasteriser threads on the same cores (the vector export avoids BLAS
for that reason, bench/README.md), and a process with no threads but its own forks cleanly.
Then the render core, every module a worker imports, loaded once here with the collector off,
then frozen (server/startup_gc.py), so that a worker's garbage collections do not write to (and
so copy) the pages of the objects it inherited.
"""

import os

from .. import startup_gc

startup_gc.pause()
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy's first import

from ..start_marks import mark  # noqa: E402
from . import process  # noqa: E402, F401

startup_gc.settle()
mark("fork server: preload done")
