"""The one module with raw GL (PyOpenGL) beside moderngl, for what moderngl 5.13 lacks:
rectangle textures (GL_TEXTURE_RECTANGLE, read through ``sampler2DRect``), stencil
(a depth-stencil attachment and the stencil state) and writing a texture array's mip level.

PyOpenGL is imported lazily, with ``PYOPENGL_PLATFORM=egl`` set first, by the first call that
needs it: only a process that has made a GL context (the render worker, the render-core tests)
ever gets here, so the web process never loads GL (tests/test_worker.py checks its maps).
Raw calls run on whatever context is current: moderngl's, made current by ``create_context``.

moderngl does not know the ``sampler2DRect`` uniform type (its value reads back garbage and a
set is wrong), so rectangle samplers are set here with glProgramUniform1i.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

_GL: Any = None


def gl() -> Any:
    """The PyOpenGL ``GL`` module, imported on first use with the EGL platform."""
    global _GL
    if _GL is None:
        os.environ["PYOPENGL_PLATFORM"] = "egl"  # before the first import of OpenGL
        from OpenGL import GL

        _GL = GL
    return _GL


def max_varying_components() -> int:
    """GL_MAX_VARYING_COMPONENTS, straight from the driver (moderngl's table lacks it)."""
    return int(gl().glGetIntegerv(gl().GL_MAX_VARYING_COMPONENTS))


def frag_data_location(program: int, name: str) -> int:
    """The colour attachment a linked program's fragment output ``name`` writes; -1 when it is
    not an active output (declared and never written, or not declared)."""
    return int(gl().glGetFragDataLocation(program, name))


def write_array_level(
    texture: int, unit: int, level: int, size: tuple[int, int, int], components: int, data: bytes
) -> None:
    """Write mip ``level`` of the 2D texture array ``texture`` (its storage allocated already,
    by moderngl's build_mipmaps): (width, height, layers) at that level, uint8 rows packed.
    Bound on ``unit`` (moderngl's default unit, where it binds what it configures)."""
    g = gl()
    fmt = {1: g.GL_RED, 2: g.GL_RG, 3: g.GL_RGB, 4: g.GL_RGBA}[components]
    g.glActiveTexture(g.GL_TEXTURE0 + unit)
    g.glBindTexture(g.GL_TEXTURE_2D_ARRAY, texture)
    g.glPixelStorei(g.GL_UNPACK_ALIGNMENT, 1)
    w, h, layers = size
    g.glTexSubImage3D(
        g.GL_TEXTURE_2D_ARRAY, level, 0, 0, 0, w, h, layers, fmt, g.GL_UNSIGNED_BYTE, data
    )


# -- rectangle textures ------------------------------------------------------------------------


@dataclass
class RectTexture:
    """A GL_TEXTURE_RECTANGLE: no mipmaps, clamp to edge, NEAREST, addressed in pixels."""

    glo: int
    size: tuple[int, int]
    dtype: str
    nbytes: int = 0  # for the target pool's budget
    serial: int = 0

    def release(self) -> None:
        if self.glo:
            gl().glDeleteTextures([self.glo])
            self.glo = 0


def rect_texture(width: int, height: int, dtype: str) -> RectTexture:
    GL = gl()
    glo = int(GL.glGenTextures(1))
    GL.glBindTexture(GL.GL_TEXTURE_RECTANGLE, glo)
    for pname in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
        GL.glTexParameteri(GL.GL_TEXTURE_RECTANGLE, pname, GL.GL_NEAREST)
    for pname in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T):
        GL.glTexParameteri(GL.GL_TEXTURE_RECTANGLE, pname, GL.GL_CLAMP_TO_EDGE)
    internal, kind = (GL.GL_RGBA8, GL.GL_UNSIGNED_BYTE)
    if dtype in ("f2", "f4"):  # uploaded as floats either way; nothing is uploaded here
        internal, kind = (GL.GL_RGBA16F if dtype == "f2" else GL.GL_RGBA32F, GL.GL_FLOAT)
    GL.glTexImage2D(GL.GL_TEXTURE_RECTANGLE, 0, internal, width, height, 0, GL.GL_RGBA, kind, None)
    GL.glBindTexture(GL.GL_TEXTURE_RECTANGLE, 0)
    texel = {"f2": 8, "f4": 16}.get(dtype, 4)
    return RectTexture(glo, (width, height), dtype, width * height * texel)


def copy_to_rect(rect: RectTexture, source_fbo: int) -> None:
    """Copy colour attachment 0 of the framebuffer ``source_fbo`` into ``rect`` (same size)."""
    GL = gl()
    w, h = rect.size
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, source_fbo)
    GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
    GL.glBindTexture(GL.GL_TEXTURE_RECTANGLE, rect.glo)
    GL.glCopyTexSubImage2D(GL.GL_TEXTURE_RECTANGLE, 0, 0, 0, 0, 0, w, h)
    GL.glBindTexture(GL.GL_TEXTURE_RECTANGLE, 0)


def blit_color(source_fbo: int, target_fbo: int, size: tuple[int, int]) -> None:
    """Copy colour attachment 0 of one framebuffer into another of the same size (the scissor
    test applies, nothing else of the fragment pipeline)."""
    GL = gl()
    w, h = size
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, source_fbo)
    GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, target_fbo)
    GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_COLOR_BUFFER_BIT, GL.GL_NEAREST)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, target_fbo)


def texture_barrier() -> None:
    """glTextureBarrier (GL 4.5): what was drawn before is visible to the next draw's reads of
    the same texture, which may then read and write each texel once (ARB_texture_barrier)."""
    gl().glTextureBarrier()


def bind_rect(rect: RectTexture, unit: int) -> None:
    """Bind ``rect`` to texture unit ``unit`` (binding.py points the sampler at it)."""
    GL = gl()
    GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
    GL.glBindTexture(GL.GL_TEXTURE_RECTANGLE, rect.glo)


def set_sampler(program: int, sampler: str, unit: int) -> None:
    """Point a program's (rectangle) sampler at texture unit ``unit``."""
    GL = gl()
    location = GL.glGetUniformLocation(program, sampler)
    if location >= 0:
        GL.glProgramUniform1i(program, location, unit)


# -- stencil -----------------------------------------------------------------------------------


@dataclass
class DepthStencil:
    """A GL_DEPTH24_STENCIL8 renderbuffer, shared by the framebuffers of one stencil group."""

    glo: int
    size: tuple[int, int]
    serial: int | None = None  # GpuCache.serial's number for it (GL names are reused)

    def release(self) -> None:
        if self.glo:
            gl().glDeleteRenderbuffers(1, [self.glo])
            self.glo = 0


def depth_stencil(width: int, height: int) -> DepthStencil:
    GL = gl()
    glo = int(GL.glGenRenderbuffers(1))
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, glo)
    GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH24_STENCIL8, width, height)
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, 0)
    return DepthStencil(glo, (width, height))


def stencil_framebuffer(color_texture: int, stencil: DepthStencil) -> int:
    """A framebuffer of a moderngl texture (its ``.glo``) on colour attachment 0 and ``stencil``
    on GL_DEPTH_STENCIL_ATTACHMENT; wrap the id with ``ctx.detect_framebuffer`` (whose release
    then deletes it)."""
    GL = gl()
    fbo = int(GL.glGenFramebuffers(1))
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
    GL.glFramebufferTexture2D(
        GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_TEXTURE_2D, color_texture, 0
    )
    GL.glFramebufferRenderbuffer(
        GL.GL_FRAMEBUFFER, GL.GL_DEPTH_STENCIL_ATTACHMENT, GL.GL_RENDERBUFFER, stencil.glo
    )
    status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
    if status != GL.GL_FRAMEBUFFER_COMPLETE:
        GL.glDeleteFramebuffers(1, [fbo])
        raise RuntimeError(f"stencil framebuffer incomplete: 0x{int(status):x}")
    return fbo


def clear_stencil(value: int = 0) -> None:
    """Clear the bound framebuffer's stencil (moderngl's clear leaves stencil alone)."""
    GL = gl()
    GL.glStencilMask(0xFF)
    GL.glClearStencil(value)
    GL.glClear(GL.GL_STENCIL_BUFFER_BIT)


def stencil_mark(ref: int) -> None:
    """Following draws write ``ref`` into the stencil wherever a fragment survives."""
    GL = gl()
    GL.glEnable(GL.GL_STENCIL_TEST)
    GL.glStencilMask(0xFF)
    GL.glStencilFunc(GL.GL_ALWAYS, ref, 0xFF)
    GL.glStencilOp(GL.GL_KEEP, GL.GL_KEEP, GL.GL_REPLACE)


def stencil_equal(ref: int) -> None:
    """Following draws touch only pixels whose stencil equals ``ref``; the stencil is kept."""
    GL = gl()
    GL.glEnable(GL.GL_STENCIL_TEST)
    GL.glStencilMask(0x00)
    GL.glStencilFunc(GL.GL_EQUAL, ref, 0xFF)
    GL.glStencilOp(GL.GL_KEEP, GL.GL_KEEP, GL.GL_KEEP)


def stencil_off() -> None:
    """The stencil test off (and the write mask open, as GL starts). Until PyOpenGL is loaded
    nothing can have turned the test on (moderngl has no stencil API): nothing to do, and the
    worker does not load PyOpenGL for frames without stencil or rectangle textures."""
    if _GL is None:
        return
    GL = gl()
    GL.glDisable(GL.GL_STENCIL_TEST)
    GL.glStencilMask(0xFF)
