"""The garbage collector while a process starts: off while it imports, then everything made so
far frozen.

Importing the web side (FastAPI, the preset's pydantic models, the routes) or the render core
allocates a few hundred thousand objects that live as long as the process. The collector would
traverse them some 160 times on the way: 9 % of the web process's start (2.14 -> 1.95 G
instructions under callgrind; 2.6 % of the fork server's preload), and again at every full
collection after (~55 ms each, in the middle of a request). Off while importing, then
``gc.freeze()``: they move to the permanent generation, which no collection visits. The few
hundred objects of cyclic garbage the imports leave (763 in the web process) are kept.
"""

from __future__ import annotations

import gc


def pause() -> None:
    """Before the imports."""
    gc.disable()


def settle() -> None:
    """After them: what exists now is never collected (nor traversed); collection resumes."""
    gc.freeze()
    gc.enable()
