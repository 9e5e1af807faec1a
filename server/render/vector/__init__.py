"""Technical illustration out as vectors: the visible edges of the explicit-edges drawing
(silhouettes per view, borders, creases, material edges) as SVG or PDF strokes, hidden lines
removed against the scene's depth buffer.

``build.build_drawing`` makes a Drawing (numpy and shapely, no GL); ``svg.write_svg`` and
``pdf.write_pdf`` write it. The worker reads the depth back (``render/scene_depth.py``) and
joins the preset's styles to this (``server/vector_export.py``).
"""

from .build import build_drawing, make_view
from .drawing import CLASSES, Drawing, Group, StrokeStyle, VectorOptions, View
from .pdf import write_pdf
from .svg import write_svg
from .visibility import VectorLimitError

__all__ = [
    "CLASSES",
    "Drawing",
    "Group",
    "StrokeStyle",
    "VectorLimitError",
    "VectorOptions",
    "View",
    "build_drawing",
    "make_view",
    "write_pdf",
    "write_svg",
]
