"""What a vector export is made of, as plain data: the view, each edge class's stroke style,
and the finished drawing (groups of polylines in output pixels), shared by the builder and the
SVG and PDF writers."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# The edge classes as the explicit-edges geometry shader ranks them (shaders/edges/
# edge_lines.geom): an edge is the first of these that it is and that is switched on.
CLASSES = ("silhouette", "border", "crease", "material")
SILHOUETTE, BORDER, CREASE, MATERIAL = range(4)
# Bottom to top in the file: silhouettes over creases over the rest, as on screen.
PAINT_ORDER = (MATERIAL, BORDER, CREASE, SILHOUETTE)
# Hidden pieces (drafting convention): thin and dashed, in their class's colour.
HIDDEN_WIDTH = 1.0
HIDDEN_DASH = (4.0, 3.0)


@dataclass(frozen=True)
class StrokeStyle:
    """One class's stroke: drawn at all, its colour (RGB in 0..1) and width in output pixels."""

    enabled: bool
    color: tuple[float, float, float]
    width: float


@dataclass(frozen=True)
class View:
    """Where the mesh is seen from, as the scene pass sees it: object-to-world ``model``,
    world-to-view ``view``, view-to-clip ``proj`` (4x4, column vectors), the eye and the unit
    forward direction in world space, and the output size in pixels."""

    model: np.ndarray
    view: np.ndarray
    proj: np.ndarray
    eye: np.ndarray
    forward: np.ndarray
    orthographic: bool
    width: int
    height: int


@dataclass(frozen=True)
class VectorOptions:
    """styles: one StrokeStyle per class, in CLASSES order. depth_offset: the technique's pull
    toward the eye in NDC depth (the same number the GPU uses). hidden: also the hidden pieces,
    dashed."""

    styles: tuple[StrokeStyle, StrokeStyle, StrokeStyle, StrokeStyle]
    crease_angle: float = 60.0
    depth_offset: float = 0.0005
    hidden: bool = False


@dataclass
class Group:
    """Polylines of one class (``hidden`` for the dashed hidden pieces): each an (N, 2) float
    array in output pixels (x right, y down from the top-left corner), with whether it closes."""

    name: str
    style: StrokeStyle
    paths: list[np.ndarray] = field(default_factory=list)
    closed: list[bool] = field(default_factory=list)
    hidden: bool = False

    @property
    def element_id(self) -> str:
        return f"hidden-{self.name}" if self.hidden else self.name


@dataclass
class Drawing:
    """The export: groups bottom to top, an optional shaded image (H, W, 3) uint8 underneath,
    and what it took (counts and milliseconds, for the API's headers and the benchmark)."""

    width: int
    height: int
    groups: list[Group]
    title: str = ""
    underlay: np.ndarray | None = None
    stats: dict[str, float] = field(default_factory=dict)

    def path_count(self) -> int:
        return sum(len(g.paths) for g in self.groups)

    def counts(self) -> dict[str, int]:
        """Paths per group id, e.g. {"silhouette": 1, "crease": 2, "hidden-crease": 3}."""
        return {g.element_id: len(g.paths) for g in self.groups}
