"""One MeshDraw: geometry derived from the scene's mesh, drawn with its fixed-function state
(cull, polygon offset, depth test and writes, colour writes) into the bound framebuffer."""

from __future__ import annotations

import moderngl
import numpy as np

from ..gpu_cache import MeshBuffer
from ..meshes import view_cull
from ..meshes.edge_geometry import edge_line_rows, expansion_geometry
from ..meshes.edges import edge_table
from ..meshes.view_cull import with_still_rows
from ..plan import MeshDraw
from ..uniforms import set_uniforms
from .frame import FrameState

EDGE_LINE_FORMAT = ("3f 3f 3f 1f", ("in_position", "in_n1", "in_n2", "in_class"))
EXPANSION_FORMAT = ("3f 3f", ("in_position", "in_normal"))
NORMAL = slice(3, 6)  # the normal columns of both row formats


def geometry_buffer(frame: FrameState, draw: MeshDraw) -> MeshBuffer:
    mesh, cache = frame.mesh, frame.cache
    if draw.geometry in ("mesh", "smooth_mesh"):
        normals = frame.normals if draw.geometry == "mesh" else "smooth"
        buffer = cache.mesh_buffer(mesh, normals, frame.crease_split)
        if draw.view_cull != "silhouette":
            return buffer
        # The same rows followed by copies that stay in place (silhouette strips).
        base = buffer
        return cache.rows_buffer(
            f"{base.key}:still",
            lambda: (with_still_rows(base.rows, NORMAL), base.indices),
            base.fmt,
            base.attributes,
        )
    angle = draw.crease_angle
    if draw.geometry == "edge_lines":
        fmt, names = EDGE_LINE_FORMAT
        key = f"{mesh.digest()}:edge_lines:{angle}"
        return cache.rows_buffer(
            key, lambda: edge_line_rows(mesh, edge_table(mesh, angle)), fmt, names
        )
    fmt, names = EXPANSION_FORMAT

    def expansion() -> tuple[np.ndarray, np.ndarray]:
        rows, indices = expansion_geometry(mesh, edge_table(mesh, angle))
        return with_still_rows(rows, NORMAL), indices

    # Indexed: every vertex of the expanded shell is a face corner (a third of the rows); the
    # corners' copies that stay in place follow, for the silhouette strips.
    return cache.rows_buffer(f"{mesh.digest()}:expansion", expansion, fmt, names)


def view_subset(frame: FrameState, draw: MeshDraw, buffer: MeshBuffer) -> MeshBuffer:
    """The triangles of ``buffer`` that ``draw.view_cull`` keeps for this frame's view."""
    assert draw.view_cull is not None and buffer.indices is not None
    mesh = frame.mesh
    triangles = buffer.indices.reshape(-1, 3)
    cam = view_cull.ViewCamera.from_uniforms(frame.common)
    table = edge_table(mesh, draw.crease_angle)
    if draw.view_cull != "silhouette":
        _, threshold = draw.view_cull
        assert buffer.rows is not None
        if "positions" not in buffer.cpu:
            buffer.cpu["positions"] = np.ascontiguousarray(buffer.rows[:, 0:3], np.float32)
            buffer.cpu["normals"] = np.ascontiguousarray(buffer.rows[:, 3:6], np.float32)
        keep = view_cull.grazing_faces(
            buffer.cpu["positions"], buffer.cpu["normals"], triangles, cam, threshold
        )
        keep = view_cull.grow_by_a_ring(mesh.faces, keep, mesh.vertex_count)
        return frame.cache.subset(buffer, triangles[keep].reshape(-1))
    geometry = buffer.cpu.get("silhouette")
    if geometry is None:
        if draw.geometry == "expansion":
            # Rows 3i + k: corner k of the i-th face with a normal.
            drawn = table.face_normal.any(axis=1)
            face_rows = np.full((mesh.triangle_count, 3), -1, dtype=np.int64)
            face_rows[drawn] = np.arange(3 * int(drawn.sum())).reshape(-1, 3)
            corner_vertex = mesh.faces[drawn].reshape(-1)[triangles]
        else:  # the shaded mesh: its triangles are the faces, in order
            face_rows, corner_vertex = triangles.astype(np.int64), mesh.faces
        assert buffer.rows is not None  # the rows, then their copies that stay in place
        geometry = buffer.cpu["silhouette"] = view_cull.SilhouetteRows.build(
            mesh, table, face_rows, triangles, corner_vertex, len(buffer.rows) // 2
        )
    return frame.cache.subset(buffer, view_cull.silhouette_local(geometry, cam))


def draw_mesh(frame: FrameState, fbo: moderngl.Framebuffer, draw: MeshDraw) -> None:
    ctx = frame.ctx
    program = frame.cache.program(draw.program, frame.files)
    set_uniforms(program, frame.common)
    set_uniforms(program, draw.uniforms)
    for unit, (name, spec) in enumerate(draw.textures.items()):
        frame.cache.texture(spec).use(location=unit)
        set_uniforms(program, {name: unit})
    buffer = geometry_buffer(frame, draw)
    if draw.view_cull is not None:
        buffer = view_subset(frame, draw, buffer)
    fbo.color_mask = (draw.color_write,) * 4
    fbo.depth_mask = draw.depth_write
    fbo.use()
    if draw.depth_test:
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<="
    else:
        ctx.disable(moderngl.DEPTH_TEST)
    if draw.cull == "none":
        ctx.disable(moderngl.CULL_FACE)
    else:
        ctx.enable(moderngl.CULL_FACE)
        ctx.cull_face = draw.cull
    ctx.polygon_offset = draw.polygon_offset
    mode = moderngl.LINES if draw.geometry == "edge_lines" else moderngl.TRIANGLES
    try:
        if buffer.index_count:
            frame.cache.vao(program, buffer).render(mode, vertices=buffer.index_count)
    finally:
        ctx.polygon_offset = (0.0, 0.0)
        ctx.disable(moderngl.CULL_FACE)
        ctx.depth_func = "<"
        fbo.color_mask = (True,) * 4
        fbo.depth_mask = True
