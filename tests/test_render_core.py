"""The render core in-process: orientation, caching, targets, multisampling, limits report."""

from __future__ import annotations

import numpy as np
import pytest

from server.render.gl_context import describe
from server.render.renderer import TargetError
from server.schema_types import rgb
from server.targets import available_targets

from .helpers import ortho_sphere, preset

BG = np.array([0, 0, 0])


def test_readback_is_top_down(renderer):
    # The camera looks at a point below the sphere, so the sphere is in the upper half.
    p = ortho_sphere({"mode": "single"}, size=64)
    cam = {"type": "orthographic", "eye": [0, -1.2, 5], "target": [0, -1.2, 0], "height": 4}
    p = p.model_copy(
        update={
            "scene": p.scene.model_copy(update={"camera": type(p.scene.camera).model_validate(cam)})
        }
    )
    img = renderer.render(p).pixels
    assert img.shape == (64, 64, 3)
    top, bottom = img[8, 32], img[56, 32]
    assert (top != BG).any() and (bottom == BG).all()


def test_light_from_plus_x_lights_the_right_side(renderer):
    p = ortho_sphere({"mode": "two_tone", "lighting": "per_fragment"}, size=64, light=(1, 0, 0))
    img = renderer.render(p).pixels
    lit = np.array(rgb(p.material.params.lit_color)) * 255
    shadow = np.array(rgb(p.material.params.shadow_color)) * 255
    assert np.abs(img[32, 54] - lit).max() <= 1
    assert np.abs(img[32, 10] - shadow).max() <= 1


def test_changing_a_uniform_parameter_builds_nothing(renderer):
    p = ortho_sphere({"threshold": 0.5}, size=64)
    first = renderer.render(p)
    assert first.built["programs_compiled"] == 1 and first.built["meshes_uploaded"] == 1
    for params in (
        {"threshold": 0.55},
        {"threshold": 0.2, "mode": "three_tone"},
        {"mode": "single", "lit_color": "#123456"},
        {"lighting": "per_fragment"},
    ):
        again = renderer.render(ortho_sphere(params, size=64))
        assert again.built == {
            "programs_compiled": 0,
            "meshes_uploaded": 0,
            "textures_uploaded": 0,
            "framebuffers_created": 0,
        }, params


def test_texture_content_parameters_upload_only_the_texture(renderer):
    renderer.render(ortho_sphere({"method": "texture", "threshold": 0.5}, size=64))
    moved = renderer.render(ortho_sphere({"method": "texture", "threshold": 0.6}, size=64))
    assert moved.built["textures_uploaded"] == 1
    assert moved.built["programs_compiled"] == 0 and moved.built["meshes_uploaded"] == 0
    back = renderer.render(ortho_sphere({"method": "texture", "threshold": 0.5}, size=64))
    assert back.built["textures_uploaded"] == 0  # cached by content


def test_normal_and_depth_targets(renderer):
    p = ortho_sphere({}, size=64)
    normal = renderer.render(p, "normal").pixels.astype(int)
    # Facing the camera at the centre: view-space (0, 0, 1) -> (128, 128, 255).
    assert np.abs(normal[32, 32] - [128, 128, 255]).max() <= 3
    # Right edge of the sphere faces +x.
    assert normal[32, 60, 0] > 200
    depth = renderer.render(p, "depth").pixels.astype(int)
    assert depth[32, 32, 0] < depth[32, 58, 0] < 255  # the centre is nearest
    assert (depth[1, 1] == 255).all()  # background is far


def test_unknown_target(renderer):
    with pytest.raises(TargetError, match="final, color, normal, depth"):
        renderer.render(ortho_sphere({}, size=32), "edges")


def test_multisampling_blends_silhouettes(renderer):
    hard = renderer.render(preset(samples=1, size=[64, 64])).pixels
    soft = renderer.render(preset(samples=4, size=[64, 64])).pixels
    colours = lambda img: len(np.unique(img.reshape(-1, 3), axis=0))  # noqa: E731
    assert colours(soft) > colours(hard)


def test_gl_limits_reported(gl_ctx):
    info = describe(gl_ctx)
    assert info["renderer"] and "Core" in info["version"] or info["glsl_version"] >= 330
    limits = info["limits"]
    assert limits["max_varying_components"] >= 60
    assert limits["max_texture_size"] >= 2048
    assert limits["max_samples"] >= 1


def chain(edges: int, blooms: int) -> object:
    return preset(
        size=[32, 32],
        edges=[{"technique": "surface_angle"}] * edges,
        post=[{"technique": "bloom"}] * blooms + [{"technique": "dof"}],
        hdr="rgba16f",
    )


def test_a_long_chain_needs_the_memory_of_its_widest_step(renderer):
    """8 edge entries and 16 post entries (the schema's limits) are ~80 targets in name, but a
    target nothing reads later is handed to the next node of its kind: the chain needs the
    framebuffers and bytes of a short chain of the same steps, and dof still reads the G-buffer
    made at the start; the next frame builds nothing."""
    short = renderer.render(chain(2, 2))
    short_peak = short.target_bytes
    renderer.pool.clear()
    first = renderer.render(chain(8, 15))
    assert first.target_bytes == short_peak
    assert first.built["framebuffers_created"] == short.built["framebuffers_created"] <= 10
    again = renderer.render(chain(8, 15))
    assert again.built["framebuffers_created"] == 0
    assert np.array_equal(first.pixels, again.pixels)
    # The same chain with nothing reused (every step kept) is what main rendered before.
    kept = renderer.render(chain(8, 15), keep=available_targets(chain(8, 15)))
    assert np.array_equal(kept.pixels, first.pixels)
    assert kept.target_bytes > 8 * first.target_bytes


def test_targets_kept_between_frames_are_bounded_in_bytes(renderer):
    """Free targets beyond the budget are released after each frame (oldest first), whatever
    their number: 14 sizes of a float frame leave at most the budget plus the last frame."""
    renderer.pool.budget = 4 * 1024 * 1024
    for height in range(200, 340, 10):
        frame = renderer.render(preset(size=[256, height], samples=4, hdr="rgba32f"))
        assert frame.target_bytes > renderer.pool.budget  # one frame alone needs more
        assert renderer.pool.free_bytes() <= renderer.pool.budget
        assert renderer.pool.held_bytes() <= renderer.pool.budget + frame.target_bytes


def test_objects_built_on_a_gl_object_are_keyed_by_a_serial_not_its_gl_name(renderer):
    """GL reuses the names of released objects (NVIDIA's drivers often): a VAO or framebuffer
    cached for a released program or depth buffer must never match its successor."""
    cache = renderer.cache
    a = renderer.ctx.depth_renderbuffer((4, 4))
    first = cache.serial(a)
    assert cache.serial(a) == first  # stable for one object
    a.release()
    b = renderer.ctx.depth_renderbuffer((4, 4))  # may well get a's GL name
    assert cache.serial(b) != first
    b.release()


def test_a_shader_file_changed_on_disk_is_used_at_once(gl_ctx, tmp_path):
    """The assembled source of a program spec is remembered with the stamps of every file it
    read (an include too): a file changed on disk gives a new program on the next frame."""
    import os
    import shutil

    from server.pipeline import build_graph
    from server.render.renderer import Renderer

    from .conftest import SHADERS

    shaders = tmp_path / "shaders"
    shutil.copytree(SHADERS, shaders)
    r = Renderer(gl_ctx, shaders, tmp_path / "m", tmp_path / "u", planner=build_graph)
    try:
        p = preset(size=[32, 32], post=[{"technique": "sepia"}])
        first = r.render(p).pixels
        assert r.render(p).built["programs_compiled"] == 0
        library = shaders / "post" / "sepia.glsl"  # included by sepia.frag
        library.write_text(
            library.read_text().replace("return vec4(mix(", "return vec4(1.0) - vec4(mix(")
        )
        os.utime(library, ns=(1, 1))  # a different stamp even within the clock's resolution
        changed = r.render(p)
        assert changed.built["programs_compiled"] == 1
        assert not np.array_equal(changed.pixels, first)
    finally:
        r.cache.release()
        r.pool.clear()


def test_a_frame_that_fails_mid_draw_gives_back_every_target_it_took(renderer):
    """A node that fails while drawing (here a G-buffer-reading edge pass whose library does not
    compile) holds targets no live name reaches: they go back to the pool with the rest, so
    each failed edit in the page does not keep a frame's worth of targets for good."""
    from server.render.shader_errors import ShaderBuildError

    good = preset(size=[32, 32], samples=1, edges=[{"technique": "sobel"}])
    broken = preset(
        size=[32, 32],
        samples=1,
        edges=[{"technique": "sobel"}],
        shaders={"edges/sobel.glsl": "this is not GLSL"},
    )
    renderer.render(good)
    held = len(renderer.pool.in_use)  # the frame's asked target, until the next frame
    assert held >= 1
    for _ in range(3):
        with pytest.raises(ShaderBuildError):
            renderer.render(broken)
        assert renderer.pool.in_use == {}
        renderer.render(good)
        assert len(renderer.pool.in_use) == held
