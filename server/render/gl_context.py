"""The one place that creates a GL context: standalone, headless, over EGL.

Only the render worker calls ``create_context``; the web process never does (GL after fork
hangs, moderngl#414, and a runaway shader must be killable with its process).
"""

from __future__ import annotations

import os

import moderngl

REQUIRED_GL = 330


def llvmpipe_threads(requested: int | None = None) -> int:
    """How many rasteriser threads llvmpipe should use: the request, else 4 per core (at most
    16, llvmpipe's limit). Measured on a 2-core machine (bench/README.md): 8 threads render the
    reference scene in ~10 ms against ~15 ms with llvmpipe's default of one per core, and lose
    less after idle gaps, as a server's renders always have. GPUs ignore the variable."""
    if requested:
        return max(1, min(16, requested))
    return max(1, min(16, 4 * (os.cpu_count() or 1)))


def create_context(device_index: int | None = None, threads: int | None = None) -> moderngl.Context:
    """A core-profile context of at least GL 3.3 on the EGL device ``device_index``.

    With no index, EGL's default display is used: the GPU where one is set up, otherwise
    Mesa's llvmpipe. ``TOONLAB_EGL_DEVICE`` picks another device and
    ``TOONLAB_LLVMPIPE_THREADS`` the rasteriser threads (see config.Settings); an
    ``LP_NUM_THREADS`` already in the environment wins.
    """
    # Read by llvmpipe when EGL starts it, so it must be set before the first context.
    os.environ.setdefault("LP_NUM_THREADS", str(llvmpipe_threads(threads)))
    kwargs: dict[str, object] = {"backend": "egl", "require": REQUIRED_GL}
    if device_index is not None:
        kwargs["device_index"] = device_index
    try:
        return moderngl.create_standalone_context(**kwargs)
    except Exception as exc:  # glcontext raises bare Exceptions with the EGL reason
        raise RuntimeError(
            f"could not create an EGL OpenGL {REQUIRED_GL // 100}.{REQUIRED_GL % 100 // 10} core "
            f"context (device {device_index}): {exc}. Is Mesa's EGL installed "
            "(libegl1 libegl-mesa0 libgl1-mesa-dri)?"
        ) from exc


def describe(ctx: moderngl.Context) -> dict[str, object]:
    """Renderer, version and the limits the techniques depend on, for ``GET /api/gl``."""
    info = ctx.info
    varying_vectors = int(info.get("GL_MAX_VARYING_VECTORS", 0))
    return {
        "vendor": info.get("GL_VENDOR"),
        "renderer": info.get("GL_RENDERER"),
        "version": info.get("GL_VERSION"),
        "glsl_version": ctx.version_code,
        "limits": {
            # GL_MAX_VARYING_COMPONENTS is not in moderngl's info table; core GL defines it
            # as four times GL_MAX_VARYING_VECTORS, which is.
            "max_varying_components": varying_vectors * 4,
            "max_varying_vectors": varying_vectors,
            "max_fragment_input_components": info.get("GL_MAX_FRAGMENT_INPUT_COMPONENTS"),
            "max_texture_size": info.get("GL_MAX_TEXTURE_SIZE"),
            "max_rectangle_texture_size": info.get("GL_MAX_RECTANGLE_TEXTURE_SIZE"),
            "max_samples": info.get("GL_MAX_SAMPLES"),
            "max_color_attachments": info.get("GL_MAX_COLOR_ATTACHMENTS"),
            "max_draw_buffers": info.get("GL_MAX_DRAW_BUFFERS"),
            "max_texture_image_units": info.get("GL_MAX_TEXTURE_IMAGE_UNITS"),
            "max_geometry_output_vertices": info.get("GL_MAX_GEOMETRY_OUTPUT_VERTICES"),
            "aliased_line_width_range": list(info.get("GL_ALIASED_LINE_WIDTH_RANGE", ())),
            "min_program_texel_offset": info.get("GL_MIN_PROGRAM_TEXEL_OFFSET"),
            "max_program_texel_offset": info.get("GL_MAX_PROGRAM_TEXEL_OFFSET"),
        },
    }
