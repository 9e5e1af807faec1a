"""Covering a target with a full-screen program, in one of two ways: ``post/fullscreen.vert``'s
one attribute-less triangle, or the lecture's form, taken when the program has an
``in_position`` attribute (``post/screen_quad.vert``): two triangles whose positions and
texture coordinates are both pixel coordinates in [0,w]x[0,h], mapped to [-1,1]^2 by the
slide's projection matrix (``pixel_projection``, the old glOrtho(0, w, 0, h, -1, 1)), set as
``u_screen_proj``.
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..camera import gl_matrix
from .frame import FrameState

QUAD_FORMAT = ("2f 2f", ("in_position", "in_texcoord"))


def pixel_projection(width: int, height: int) -> np.ndarray:
    """The slide's matrix: pixel coordinates [0,w]x[0,h] to normalised device [-1,1]^2."""
    return np.array(
        [
            [2.0 / width, 0.0, 0.0, -1.0],
            [0.0, 2.0 / height, 0.0, -1.0],
            [0.0, 0.0, -1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def quad_rows(width: int, height: int) -> np.ndarray:
    """Two triangles covering [0,w]x[0,h]: (x, y, s, t) per vertex, texture coordinates in
    pixels too (what a rectangle texture takes)."""
    w, h = float(width), float(height)
    corners = [(0, 0), (w, 0), (w, h), (0, 0), (w, h), (0, h)]
    return np.array([(x, y, x, y) for x, y in corners], dtype=np.float32)


def screen_uniforms(frame: FrameState, program: moderngl.Program) -> dict[str, object]:
    """What the executor gives a full-screen program beside its plan: the slide's matrix."""
    if "in_position" not in program:
        return {}
    return {"u_screen_proj": gl_matrix(pixel_projection(frame.width, frame.height))}


def draw_screen(frame: FrameState, program: moderngl.Program) -> None:
    """Cover the bound framebuffer (its state already applied)."""
    cache = frame.cache
    if "in_position" in program:
        w, h = frame.width, frame.height
        fmt, names = QUAD_FORMAT
        quad = cache.rows_buffer(f"screen_quad:{w}x{h}", lambda: quad_rows(w, h), fmt, names)
        cache.vao(program, quad).render(moderngl.TRIANGLES, vertices=quad.index_count)
        return
    key = ("fullscreen", cache.serial(program))
    vao = cache.vaos.get(key)
    if vao is None:
        vao = cache.vaos.put(key, frame.ctx.vertex_array(program, []))
    vao.render(moderngl.TRIANGLES, vertices=3)
