"""The two switches of the lecture's full-screen pass: how the input is addressed (a real
GL_TEXTURE_RECTANGLE through sampler2DRect, texelFetch on a 2D texture, normalised coordinates
on a 2D texture) and how neighbours are found (computed in the fragment shader, precomputed in
the vertex shader into varyings, textureOffset): every combination gives identical pixels."""

from __future__ import annotations

import numpy as np
import pytest

from server.render import raw_gl
from server.render.gl_context import describe
from tests.helpers import preset

ADDRESSING = ["rectangle", "texel_fetch", "normalized"]
NEIGHBOURS = ["fragment", "varyings", "texture_offset"]


def render(renderer, technique: str, params: dict, size=(72, 56)) -> np.ndarray:
    # Not square: a swapped width and height in any addressing mode would show.
    p = preset(
        size=list(size),
        material={"technique": "gooch"},
        post=[{"technique": technique, "params": params}],
    )
    return renderer.render(p).pixels


@pytest.mark.parametrize("technique", ["sepia", "grayscale", "contrast"])
def test_addressing_modes_give_identical_pixels(renderer, technique):
    images = [render(renderer, technique, {"addressing": a}) for a in ADDRESSING]
    assert np.array_equal(images[0], images[1]) and np.array_equal(images[1], images[2])


@pytest.mark.parametrize("form", ["separable", "single_pass"])
def test_addressing_modes_give_identical_blurs(renderer, form):
    """Neighbours at the borders too: each mode clamps to the edge texel."""
    images = [
        render(renderer, "blur", {"addressing": a, "form": form, "radius": 3}) for a in ADDRESSING
    ]
    for other in images[1:]:
        assert np.array_equal(images[0], other)


@pytest.mark.parametrize("addressing", ADDRESSING)
@pytest.mark.parametrize("form", ["separable", "single_pass"])
def test_neighbour_methods_give_identical_pixels(renderer, addressing, form):
    images = [
        render(renderer, "blur", {"neighbours": n, "addressing": addressing, "form": form})
        for n in NEIGHBOURS
    ]
    for other in images[1:]:
        assert np.array_equal(images[0], other)


def test_more_taps_than_varyings_hold(renderer):
    """A 9x9 single pass has 81 taps: the varyings hold what fits (62 on llvmpipe's 128
    components), the fragment shader computes the rest, and the pixels stay identical."""
    params = {"form": "single_pass", "radius": 4, "kernel": "box"}
    a = render(renderer, "blur", {**params, "neighbours": "fragment"})
    b = render(renderer, "blur", {**params, "neighbours": "varyings"})
    assert np.array_equal(a, b)


def test_max_varying_components_reported(gl_ctx):
    """/api/gl's figure (4 x GL_MAX_VARYING_VECTORS, from moderngl's table) is the driver's
    GL_MAX_VARYING_COMPONENTS read through raw GL."""
    components = raw_gl.max_varying_components()
    assert components >= 60
    assert describe(gl_ctx)["limits"]["max_varying_components"] == components


def test_rectangle_mode_reads_a_rectangle_texture(renderer):
    """The rectangle path's program really samples a sampler2DRect (GL_SAMPLER_2D_RECT)."""
    render(renderer, "sepia", {"addressing": "rectangle"})
    GL = raw_gl.gl()
    types = set()
    for info in renderer.cache.programs.items.values():
        glo = info.program.glo
        for i in range(GL.glGetProgramiv(glo, GL.GL_ACTIVE_UNIFORMS)):
            types.add(GL.glGetActiveUniform(glo, i)[2])
    assert GL.GL_SAMPLER_2D_RECT in types
