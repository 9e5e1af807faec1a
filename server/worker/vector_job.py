"""The vector export job (op ``vector``): a preset's explicit-edges drawing as SVG or PDF.

Runs in the worker, which owns GL: the scene pass is rendered once without MSAA for its depth
buffer (render/scene_depth.py), and the drawing is built from the mesh's edge table against it
(render/vector/). The strokes are the preset's first ``explicit_edges`` entry's classes,
colours and widths; a preset without one is drawn with that technique's defaults, its
silhouettes in the colour and width of its first other edge technique that has them.
"""

from __future__ import annotations

from time import perf_counter
from typing import Any

from ..preset import Preset
from ..render.camera import camera_matrices
from ..render.meshes.edges import edge_table
from ..render.renderer import Renderer
from ..render.scene_depth import scene_depth, shaded_image
from ..render.vector import (
    Drawing,
    StrokeStyle,
    VectorLimitError,
    VectorOptions,
    build_drawing,
    make_view,
    write_pdf,
    write_svg,
)
from ..schema_types import rgb
from ..techniques.edges.explicit_edges import ExplicitEdgesParams, class_styles
from .protocol import WorkerConfig

WRITERS = {"svg": write_svg, "pdf": write_pdf}
MEDIA_TYPES = {"svg": "image/svg+xml", "pdf": "application/pdf"}


def vector_options(preset: Preset, hidden: bool = False) -> VectorOptions:
    """The stroke of each class as the preset's explicit-edges settings give it."""
    entry = next((e for e in preset.edges if e.technique == "explicit_edges"), None)
    params = entry.params if entry is not None else ExplicitEdgesParams()
    enabled, colors, widths = class_styles(params)
    if entry is None:  # silhouettes in the ink of the preset's own silhouette method, if any
        ink = next((e.params for e in preset.edges if hasattr(e.params, "color")), None)
        if ink is not None:
            colors[0] = ink.color
            widths[0] = float(getattr(ink, "width", widths[0]))
    silhouette, border, crease, material = (
        StrokeStyle(bool(on), rgb(color), float(width))
        for on, color, width in zip(enabled, colors, widths, strict=True)
    )
    styles = (silhouette, border, crease, material)
    return VectorOptions(styles, params.crease_angle, params.depth_offset, hidden)


# The stages that place the scene's surface (the material's vertex stage, the G-buffer's).
SCENE_GEOMETRY_STAGES = ("scene/mesh.vert",)


class VectorSourceError(ValueError):
    """A preset whose drawing cannot be exported as vectors (an edited vertex stage): a 422."""


def make_drawing(
    renderer: Renderer,
    preset: Preset,
    time: float = 0.0,
    hidden: bool = False,
    underlay: bool = False,
    max_edges: int | None = None,
) -> Drawing:
    """The preset's vector drawing: the mesh's edge table (VectorLimitError past ``max_edges``),
    the scene pass's depth, and with ``underlay`` the shaded scene pass under the strokes.
    ``drawing.stats`` has what it took, ``depth_ms`` (the scene pass) included."""
    start = perf_counter()
    edited = sorted(p for p in (*preset.shaders, *preset.stages) if p in SCENE_GEOMETRY_STAGES)
    if edited:
        # The drawing's edges are the mesh's own, placed by the camera on the CPU; an edited
        # vertex stage moves the surface they would be tested against and drawn over.
        raise VectorSourceError(
            f"a vector export draws the mesh where the project's vertex stage puts it; this "
            f"preset edits {', '.join(edited)}: export without that edit, or use the PNG"
        )
    options = vector_options(preset, hidden)
    spec = preset.scene.mesh
    mesh = renderer.mesh(spec.source, spec.detail, spec.up)
    table = edge_table(mesh, options.crease_angle)
    if max_edges is not None and table.edge_count > max_edges:
        raise VectorLimitError(
            f"the mesh has {table.edge_count} edges; a vector export takes at most "
            f"{max_edges} (TOONLAB_MAX_VECTOR_EDGES), to finish within the render deadline"
        )
    depth = scene_depth(renderer, preset, time)
    shaded = shaded_image(renderer, preset, time) if underlay else None
    rendered = perf_counter()
    cam = camera_matrices(preset.scene.camera, preset.width, preset.height)
    view = make_view(cam, spec.rotation, preset.width, preset.height)
    drawing = build_drawing(mesh, table, view, depth, options, preset.name, shaded)
    drawing.stats["depth_ms"] = (rendered - start) * 1000.0
    return drawing


def vector_job(renderer: Renderer, job: dict[str, Any], config: WorkerConfig) -> dict[str, Any]:
    start = perf_counter()
    preset = Preset.model_validate(job["preset"])
    fmt = job["format"]
    if fmt not in WRITERS:
        raise ValueError(f"unknown vector format {fmt!r}")  # the API checks; a bug otherwise
    drawing = make_drawing(
        renderer,
        preset,
        float(job.get("time", 0.0)),
        bool(job.get("hidden", False)),
        bool(job.get("underlay", False)),
        config.max_vector_edges,
    )
    data = WRITERS[fmt](drawing)
    return {
        "ok": True,
        "data": data,
        "format": fmt,
        "media_type": MEDIA_TYPES[fmt],
        "width": preset.width,
        "height": preset.height,
        "paths": drawing.counts(),
        "stats": drawing.stats,
        "export_ms": (perf_counter() - start) * 1000.0,
    }
