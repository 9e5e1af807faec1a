"""The scene pass's depth buffer as numpy, for the vector export's hidden-line removal.

Renders the preset's scene pass alone (target ``color``) without MSAA, so the depth read back
is the surface's at each pixel centre, exactly what a depth test there compares with, and reads
the scene target's depth attachment as float window depth. Uses only ``Renderer.render`` and
``Renderer.last_output`` (the asked target, readable until the next render: here the scene
target, whose single-sampled framebuffer carries the depth the scene pass drew).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..preset import Preset
    from .renderer import Renderer


def scene_depth(renderer: Renderer, preset: Preset, time: float = 0.0) -> np.ndarray:
    """(H, W) float32 window depth in 0..1 (1 where nothing was drawn), row 0 at the BOTTOM
    of the image, as GL reads it."""
    renderer.render(preset.model_copy(update={"samples": 1}), target="color", time=time)
    scene = renderer.last_output
    assert scene is not None
    w, h = scene.fbo.size
    raw = scene.fbo.read(components=1, attachment=-1, dtype="f4", alignment=1)
    return np.frombuffer(raw, dtype=np.float32).reshape(h, w).copy()


def shaded_image(renderer: Renderer, preset: Preset, time: float = 0.0) -> np.ndarray:
    """(H, W, 3) uint8 of the scene pass (the shading without ink), top row first, at the
    preset's own samples: the raster layer under a vector drawing."""
    return renderer.render(preset, target="color", time=time).pixels
