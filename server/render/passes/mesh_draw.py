"""Geometry derived from the scene's mesh, as GPU buffers: the shaded mesh, the same positions
with smooth normals, edge lines with both face normals, and the edge-expansion shell; and, for
a draw that culls per view (plan.py: ViewCull), the triangles this view needs of it."""

from __future__ import annotations

import numpy as np

from ..gpu_cache import MeshBuffer
from ..graph import Draw, DrawGeometry
from ..meshes import view_cull
from ..meshes.edge_geometry import edge_line_rows, expansion_geometry
from ..meshes.edges import edge_table
from ..meshes.view_cull import with_still_rows
from ..plan import ViewCull
from .frame import FrameState

EDGE_LINE_FORMAT = ("3f 3f 3f 1f", ("in_position", "in_n1", "in_n2", "in_class"))
EXPANSION_FORMAT = ("3f 3f", ("in_position", "in_normal"))
NORMAL = slice(3, 6)  # the normal columns of both row formats


def geometry_buffer(
    frame: FrameState,
    geometry: DrawGeometry,
    crease_angle: float,
    cull: ViewCull | None = None,
) -> MeshBuffer:
    mesh, cache = frame.mesh, frame.cache
    if geometry in ("mesh", "smooth_mesh"):
        normals = frame.normals if geometry == "mesh" else "smooth"
        buffer = cache.mesh_buffer(mesh, normals, frame.crease_split)
        if cull != "silhouette":
            return buffer

        def still() -> tuple[np.ndarray, np.ndarray]:
            rows, indices = cache.mesh_arrays(mesh, normals, frame.crease_split)
            return with_still_rows(rows, NORMAL), indices

        # The same rows followed by copies that stay in place (silhouette strips).
        return cache.rows_buffer(f"{buffer.key}:still", still, buffer.fmt, buffer.attributes)
    if geometry == "edge_lines":
        fmt, names = EDGE_LINE_FORMAT
        key = f"{mesh.digest()}:edge_lines:{crease_angle}"
        return cache.rows_buffer(
            key, lambda: edge_line_rows(mesh, edge_table(mesh, crease_angle)), fmt, names
        )
    fmt, names = EXPANSION_FORMAT

    def expansion() -> tuple[np.ndarray, np.ndarray]:
        rows, indices = expansion_geometry(mesh, edge_table(mesh, crease_angle))
        return with_still_rows(rows, NORMAL), indices

    # Indexed: every vertex of the expanded shell is a face corner (a third of the rows); the
    # corners' copies that stay in place follow, for the silhouette strips.
    return cache.rows_buffer(f"{mesh.digest()}:expansion", expansion, fmt, names)


def view_subset(frame: FrameState, draw: Draw, buffer: MeshBuffer) -> MeshBuffer:
    """The triangles of ``buffer`` that ``draw.view_cull`` keeps for this frame's view."""
    assert draw.view_cull is not None
    mesh, cpu = frame.mesh, buffer.cpu
    cam = view_cull.ViewCamera.from_uniforms(frame.common)
    if draw.view_cull != "silhouette":  # the shaded mesh's buffer: its arrays, once
        _, threshold = draw.view_cull
        if "triangles" not in cpu:
            normals = frame.normals if draw.geometry == "mesh" else "smooth"
            rows, indices = frame.cache.mesh_arrays(mesh, normals, frame.crease_split)
            cpu["triangles"] = np.asarray(indices).reshape(-1, 3)
            cpu["positions"] = np.ascontiguousarray(rows[:, 0:3], np.float32)
            cpu["normals"] = np.ascontiguousarray(rows[:, 3:6], np.float32)
        triangles = cpu["triangles"]
        keep = view_cull.grazing_faces(cpu["positions"], cpu["normals"], triangles, cam, threshold)
        keep = view_cull.grow_by_a_ring(mesh.faces, keep, mesh.vertex_count)
        return frame.cache.subset(buffer, triangles[keep].reshape(-1))
    assert buffer.indices is not None  # a rows buffer: the rows, then their copies in place
    geometry = cpu.get("silhouette")
    if geometry is None:  # built once per buffer; only this needs the edge table
        table = edge_table(mesh, draw.crease_angle)
        triangles = buffer.indices.reshape(-1, 3)
        if draw.geometry == "expansion":
            # Rows 3i + k: corner k of the i-th face with a normal.
            drawn = table.face_normal.any(axis=1)
            face_rows = np.full((mesh.triangle_count, 3), -1, dtype=np.int64)
            face_rows[drawn] = np.arange(3 * int(drawn.sum())).reshape(-1, 3)
            corner_vertex = mesh.faces[drawn].reshape(-1)[triangles]
        else:  # the shaded mesh: its triangles are the faces, in order
            face_rows, corner_vertex = triangles.astype(np.int64), mesh.faces
        geometry = cpu["silhouette"] = view_cull.SilhouetteRows.build(
            mesh, table, face_rows, triangles, corner_vertex, buffer.row_count // 2
        )
    return frame.cache.subset(buffer, view_cull.silhouette_local(geometry, cam))
