"""Geometry derived from the scene's mesh, as GPU buffers: the shaded mesh, the same positions
with smooth normals, edge lines with both face normals, and the edge-expansion shell."""

from __future__ import annotations

from ..gpu_cache import MeshBuffer
from ..graph import DrawGeometry
from ..meshes.edge_geometry import edge_line_rows, expansion_geometry
from ..meshes.edges import edge_table
from .frame import FrameState

EDGE_LINE_FORMAT = ("3f 3f 3f 1f", ("in_position", "in_n1", "in_n2", "in_class"))
EXPANSION_FORMAT = ("3f 3f", ("in_position", "in_normal"))


def geometry_buffer(frame: FrameState, geometry: DrawGeometry, crease_angle: float) -> MeshBuffer:
    mesh, cache = frame.mesh, frame.cache
    if geometry == "mesh":
        return cache.mesh_buffer(mesh, frame.normals, frame.crease_split)
    if geometry == "smooth_mesh":
        return cache.mesh_buffer(mesh, "smooth", frame.crease_split)
    if geometry == "edge_lines":
        fmt, names = EDGE_LINE_FORMAT
        key = f"{mesh.digest()}:edge_lines:{crease_angle}"
        return cache.rows_buffer(
            key, lambda: edge_line_rows(mesh, edge_table(mesh, crease_angle)), fmt, names
        )
    fmt, names = EXPANSION_FORMAT
    key = f"{mesh.digest()}:expansion"
    # Indexed: every vertex of the expanded shell is a face corner (a third of the rows).
    return cache.rows_buffer(
        key, lambda: expansion_geometry(mesh, edge_table(mesh, crease_angle)), fmt, names
    )
