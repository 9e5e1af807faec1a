"""Draw runners of the frame graph's executor: what one frame shares (``FrameState``), one
draw with its whole state (``run_draw``), the geometry it draws (mesh buffers, the screen)."""

from .draw import run_draw
from .frame import FrameState

__all__ = ["FrameState", "run_draw"]
