"""Marks on the way from ``toonlab serve`` to its first frame, for bench/cold_start.py.

When ``TOONLAB_START_MARKS`` names a file, ``mark(label)`` appends one line to it: the wall clock
(seconds since the epoch, so that the web process, the fork server and the worker share it),
this process's CPU time in ms, its pid and the label. Unset (always, but for that bench), a mark
costs one dictionary lookup. Imports nothing beyond the standard library's ``os`` and ``time``.
"""

from __future__ import annotations

import os
import time

ENV = "TOONLAB_START_MARKS"


def mark(label: str) -> None:
    path = os.environ.get(ENV)
    if not path:
        return
    line = f"{time.time():.6f} {time.process_time() * 1000:.1f} {os.getpid()} {label}\n"
    with open(path, "a", encoding="utf-8") as out:  # one short write: lines do not interleave
        out.write(line)
