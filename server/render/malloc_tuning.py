"""glibc's malloc, tuned for a render process (bench/README.md "The serving path").

llvmpipe does a draw's vertex work on the calling thread in buffers it allocates and frees
each frame, tens of MiB for a 65 k-triangle mesh. With glibc's defaults the freed top of the heap
goes back to the kernel after every frame (the trim threshold follows the largest free, from
128 KiB) and the next frame faults those pages in again: on this VM that doubled a draw's time
(11-20 ms against 6-7 ms for the torus at 512²), and more when other work (the PNG encode)
ran between frames, as it always does in the worker. So a render process keeps up to
``TRIM_THRESHOLD`` of freed heap, grows the heap in ``TOP_PAD`` steps, and takes blocks below
``MMAP_THRESHOLD`` from the heap; what it keeps it gives back with ``trim`` when idle.
Targets of a large frame (2048² at 8×: hundreds of MiB) are above the mmap threshold and still go
straight back to the kernel when the target pool releases them.
"""

from __future__ import annotations

import contextlib
import ctypes

TRIM_THRESHOLD = 128 << 20
TOP_PAD = 32 << 20
MMAP_THRESHOLD = 64 << 20

# mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD = -1
_M_TOP_PAD = -2
_M_MMAP_THRESHOLD = -3


def _libc() -> ctypes.CDLL | None:
    try:
        libc = ctypes.CDLL(None)
        return libc if hasattr(libc, "mallopt") and hasattr(libc, "malloc_trim") else None
    except OSError:
        return None


def tune() -> bool:
    """Apply the settings to this process (glibc only; False elsewhere: nothing changes)."""
    libc = _libc()
    if libc is None:
        return False
    ok = True
    for param, value in (
        (_M_TRIM_THRESHOLD, TRIM_THRESHOLD),
        (_M_TOP_PAD, TOP_PAD),
        (_M_MMAP_THRESHOLD, MMAP_THRESHOLD),
    ):
        ok = bool(libc.mallopt(param, value)) and ok
    return ok


def trim() -> None:
    """Give the kernel back the freed heap this process keeps (an idle worker does)."""
    libc = _libc()
    if libc is not None:
        with contextlib.suppress(OSError):
            libc.malloc_trim(0)
