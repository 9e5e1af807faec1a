"""One MeshDraw: geometry derived from the scene's mesh, drawn with its fixed-function state
(cull, polygon offset, depth test and writes, colour writes) into the bound framebuffer."""

from __future__ import annotations

import moderngl

from ..gpu_cache import MeshBuffer
from ..meshes.edge_geometry import edge_line_rows, expansion_geometry
from ..meshes.edges import edge_table
from ..plan import MeshDraw
from ..uniforms import set_uniforms
from .frame import FrameState

EDGE_LINE_FORMAT = ("3f 3f 3f 1f", ("in_position", "in_n1", "in_n2", "in_class"))
EXPANSION_FORMAT = ("3f 3f", ("in_position", "in_normal"))


def geometry_buffer(frame: FrameState, draw: MeshDraw) -> MeshBuffer:
    mesh, cache = frame.mesh, frame.cache
    if draw.geometry == "mesh":
        return cache.mesh_buffer(mesh, frame.normals, frame.crease_split)
    if draw.geometry == "smooth_mesh":
        return cache.mesh_buffer(mesh, "smooth", frame.crease_split)
    angle = draw.crease_angle
    if draw.geometry == "edge_lines":
        fmt, names = EDGE_LINE_FORMAT
        key = f"{mesh.digest()}:edge_lines:{angle}"
        return cache.rows_buffer(
            key, lambda: edge_line_rows(mesh, edge_table(mesh, angle)), fmt, names
        )
    fmt, names = EXPANSION_FORMAT
    key = f"{mesh.digest()}:expansion"
    # Indexed: every vertex of the expanded shell is a face corner (a third of the rows).
    return cache.rows_buffer(
        key, lambda: expansion_geometry(mesh, edge_table(mesh, angle)), fmt, names
    )


def draw_mesh(frame: FrameState, fbo: moderngl.Framebuffer, draw: MeshDraw) -> None:
    ctx = frame.ctx
    program = frame.cache.program(draw.program, frame.files)
    set_uniforms(program, frame.common)
    set_uniforms(program, draw.uniforms)
    for unit, (name, spec) in enumerate(draw.textures.items()):
        frame.cache.texture(spec).use(location=unit)
        set_uniforms(program, {name: unit})
    buffer = geometry_buffer(frame, draw)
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
