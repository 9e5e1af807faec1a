"""From a mesh, its edge table, the view and the scene's depth to a Drawing: classify each edge
for this view, split it where it goes hidden, chain the pieces of each class into strokes.
Pure numpy and shapely: the depth buffer is read back by the worker (render/scene_depth.py)."""

from __future__ import annotations

import time

import numpy as np

from ..camera import CameraMatrices, euler_xyz
from ..meshes.edge_table import EdgeTable
from ..meshes.mesh import MeshData
from .chains import chain
from .classify import NOT_DRAWN, classify, silhouette_outward, world_positions
from .drawing import CLASSES, PAINT_ORDER, SILHOUETTE, Drawing, Group, VectorOptions, View
from .visibility import split_edges


def make_view(
    cam: CameraMatrices, rotation: tuple[float, float, float], width: int, height: int
) -> View:
    """The View of a scene: its camera's matrices and the mesh's rotation (degrees, X then Y
    then Z, as the scene pass's model matrix)."""
    return View(
        euler_xyz(rotation),
        cam.view,
        cam.proj,
        cam.eye,
        cam.forward,
        cam.orthographic,
        width,
        height,
    )


def build_drawing(
    mesh: MeshData,
    table: EdgeTable,
    view: View,
    depth: np.ndarray,
    options: VectorOptions,
    title: str = "",
    underlay: np.ndarray | None = None,
) -> Drawing:
    """The drawing of ``mesh`` from ``view``: ``depth`` is the scene pass's window depth, row 0
    at the bottom (see visibility.split_edges); ``underlay`` an (H, W, 3) image to put under
    the strokes."""
    clock = time.perf_counter()
    world = world_positions(mesh.positions, view)
    kinds = classify(world, table, view, options.styles)
    classified = time.perf_counter()
    pieces = split_edges(
        world, mesh.faces, table, kinds, view, depth, options.depth_offset, options.hidden
    )
    split = time.perf_counter()
    groups: list[Group] = []
    layers = [True, False] if options.hidden else [True]
    for visible in sorted(layers):  # hidden (False) first: under the visible strokes
        for cls in PAINT_ORDER:
            style = options.styles[cls]
            if not style.enabled:
                continue
            mine = pieces.select((pieces.kind == cls) & (pieces.visible == visible))
            shift = None
            if cls == SILHOUETTE and visible:  # outside the outline, as the GPU widens it
                out = silhouette_outward(world, table, view, mine.edge)
                shift = out * (0.5 * style.width)
            paths, closed = chain(mine.start_node, mine.end_node, mine.start, mine.end, shift)
            groups.append(Group(CLASSES[cls], style, paths, closed, hidden=not visible))
    done = time.perf_counter()
    drawing = Drawing(view.width, view.height, groups, title, underlay)
    drawing.stats = {
        "edges": float(table.edge_count),
        "drawn_edges": float(np.count_nonzero(kinds != NOT_DRAWN)),
        "samples": float(pieces.samples),
        "pieces": float(len(pieces.edge)),
        "paths": float(drawing.path_count()),
        "classify_ms": (classified - clock) * 1000.0,
        "visibility_ms": (split - classified) * 1000.0,
        "chain_ms": (done - split) * 1000.0,
    }
    return drawing
