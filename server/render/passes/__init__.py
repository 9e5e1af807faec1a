"""Pass runners: one small unit per kind of pass, each reading targets and writing one.

``frame.FrameState`` carries what a frame shares (mesh, uniforms, targets so far); the
renderer (the composer) calls ``run_layer`` and ``run_screen`` in plan order.
"""

from .frame import FrameState
from .layer import run_layer
from .screen import composite, fullscreen, run_screen

__all__ = ["FrameState", "composite", "fullscreen", "run_layer", "run_screen"]
