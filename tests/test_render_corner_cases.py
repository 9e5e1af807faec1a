"""Corner cases of the frame graph, fused post chains, the stencil path, the target pool and
the probe: unbound samplers, unused edited libraries, HDR values through identity effects, a
GL error inside a frame, the pool's release budget. Each test says what it shows."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from server.config import REPO_ROOT
from server.preset import Preset
from server.render.target_pool import TargetPool
from server.targets import available_targets
from server.techniques.post.stencil import StencilParams, effect_params
from tests.helpers import TOKEN, preset

SEPIA_FRAG = (REPO_ROOT / "shaders" / "post" / "sepia.frag").read_text()
SEPIA_CALL = "frag_color = sepia_effect(source_at(v_pixel), u_amount, u_ceiling);"


def sepia_with(declarations: str, added: str) -> str:
    """post/sepia.frag with extra uniforms declared and ``added`` summed into its colour."""
    source = SEPIA_FRAG.replace("out vec4 frag_color;", f"out vec4 frag_color;\n{declarations}")
    source = source.replace(SEPIA_CALL, SEPIA_CALL[:-1] + f" + {added};")
    assert source != SEPIA_FRAG and added in source
    return source


def sepia_scene(**changes: object) -> Preset:
    return preset(size=[32, 32], material={"technique": "gooch"}, post=[{"technique": "sepia"}],
                  **changes)  # fmt: skip


# -- 1. an unbound sampler of edited GLSL reads whatever moderngl bound last --------------------


def test_an_unbound_sampler_reads_transparent_black_on_a_fresh_renderer(renderer):
    """binding.py: a sampler nobody binds reads NULL_UNIT (31), a 1x1 transparent black texture.
    But 31 is also moderngl's ctx.default_texture_unit, where it binds every texture it creates
    or configures: the targets a fresh renderer makes mid-frame replace the null texture, so
    the first frame reads a target (the image) and the second black; the frame depends on what
    the worker did before."""
    plain = renderer.render(sepia_scene()).pixels
    edited = sepia_scene(shaders={
        "post/sepia.frag": sepia_with("uniform sampler2D u_extra;", "texture(u_extra, vec2(0.5))")
    })  # fmt: skip
    fresh = type(renderer)(
        renderer.ctx, REPO_ROOT / "shaders", renderer.meshes_dir, renderer.uploads_dir,
        planner=renderer.planner,
    )  # fmt: skip
    try:
        first = fresh.render(edited).pixels
        second = fresh.render(edited).pixels
    finally:
        fresh.cache.release()
    assert np.array_equal(second, plain)  # black adds nothing
    assert np.array_equal(first, plain)  # nor on the first frame: no stale texel


def test_unbound_samplers_of_two_types_still_draw(renderer):
    """Two unbound samplers of different types (a sampler2D and a samplerCube) both point at
    NULL_UNIT: GL refuses the draw (GL_INVALID_OPERATION, 'two sampler types on one unit'),
    the frame comes back black with a 200 and gl_error is never looked at."""
    plain = renderer.render(sepia_scene()).pixels
    edited = sepia_scene(shaders={"post/sepia.frag": sepia_with(
        "uniform sampler2D u_extra;\nuniform samplerCube u_env;",
        "texture(u_extra, vec2(0.5)) + texture(u_env, vec3(1.0))",
    )})  # fmt: skip
    renderer.render(edited)  # the first frame's targets are made; then compare the next one
    again = renderer.render(edited).pixels
    error = renderer.ctx.error
    assert error == "GL_NO_ERROR"  # not GL_INVALID_OPERATION
    assert np.array_equal(again, plain)


# -- 2. a fused chain includes every effect library, used or not --------------------------------


def test_a_fused_chain_does_not_compile_an_unused_effects_edited_library(renderer):
    """A fused chain compiles only its own effects' libraries: an edit of post/tone_mapping.glsl
    (valid alone, e.g. a helper named like another library's function) leaves a contrast+sepia
    chain that never tone-maps as it is, fused or unfused (an intermediate asked for)."""
    library = (REPO_ROOT / "shaders" / "post" / "tone_mapping.glsl").read_text()
    edit = library + "\nvec4 sepia_effect(vec4 c, float a, float b) { return c; }\n"
    post = [{"technique": "contrast"}, {"technique": "sepia"}]
    base = {"size": [32, 32], "material": {"technique": "gooch"}, "post": post}
    plain = renderer.render(preset(**base)).pixels
    edited = preset(**base, shaders={"post/tone_mapping.glsl": edit})
    unfused = renderer.render(edited, keep=available_targets(edited)[4:]).pixels
    assert np.array_equal(unfused, plain)
    fused = renderer.render(edited).pixels
    assert np.array_equal(fused, plain)


# -- 3. the ripple's intermediate copies are 8-bit on an HDR frame ------------------------------

HDR_BASE = json.loads((REPO_ROOT / "presets" / "post-hdr-reinhard-teapot.json").read_text())


def test_a_ripple_that_moves_nothing_keeps_an_hdr_frames_values(renderer):
    """ripple.scene and ripple.refract do not advance the image, so lowering keeps their
    declared f1: an HDR image is clamped at 1 before the tone mapper (a ripple of amplitude 0
    and opacity 0, an identity, changes the tone-mapped frame)."""
    data = {**HDR_BASE, "size": [96, 96], "samples": 1}
    reference = renderer.render(Preset.model_validate(data), keep=("color",)).pixels
    assert renderer.read_float(renderer.last_targets["color"])[..., :3].max() > 2.0
    ripple = {"technique": "ripple", "params": {"amplitude": 0.0, "opacity": 0.0}}
    again = renderer.render(Preset.model_validate({**data, "post": [ripple, *data["post"]]}))
    assert np.array_equal(again.pixels, reference)  # not clamped at 1


# -- 4. a stencil area's effect stores at the frame's format, not its own -----------------------


def test_a_stencil_areas_effect_on_an_hdr_frame_is_the_full_screen_effect(renderer):
    """On an rgba16f frame, dof (like bloom and convolution) writes rgba32f full-screen; through
    the stencil its last pass joins the group node, whose format is the blit's (the frame's
    rgba16f), so the area differs from the full-screen effect (66 px by 1/255 here)."""
    base = {"size": [57, 48], "material": {"technique": "gooch"}, "hdr": "rgba16f",
            "scene": {"lights": [{"intensity": 2.0}]}}  # fmt: skip
    area = {"shape": "rect", "rect": [0, 0, 1, 1], "effect": "dof",
            "params": {"focus_distance": 6.758}}  # fmt: skip
    params = {"areas": [area]}
    sp = StencilParams.model_validate(params)
    dof = effect_params(sp.areas[0], sp).model_dump(mode="json")
    stencil = renderer.render(preset(**base, post=[{"technique": "stencil", "params": params}]))
    full = renderer.render(preset(**base, post=[{"technique": "dof", "params": dof}]))
    assert np.array_equal(stencil.pixels, full.pixels)


# -- 5. a schema-valid stencil preset that is a 500 ---------------------------------------------


def test_an_area_params_that_clash_with_the_stencils_shorthand_are_a_422(client):
    """Area validates its params over the technique's defaults (radius 3), but the effect is
    built over the stencil's shorthand (blur: single_pass at blur_radius): texture_offset with
    blur_radius 8 passes the preset model and then fails building, a 500 on /api/targets and
    /api/render."""
    area = {"effect": "blur", "params": {"neighbours": "texture_offset"}}
    stencil = {"technique": "stencil", "params": {"blur_radius": 8, "areas": [area]}}
    body = {"size": [48, 48], "post": [stencil]}
    for path in ("/api/targets", "/api/render"):
        r = client.post(path, json=body, headers=TOKEN)
        assert r.status_code == 422, (path, r.status_code, r.text)  # never a 500
        assert "radius" in r.text


# -- 6. the pool's budget walk over-evicts ------------------------------------------------------


def test_end_frame_releases_no_more_than_the_budget_asks():
    """TargetPool.end_frame subtracts only the popped target's bytes, not those of the free
    targets its release cascades to (built on its depth buffer), so it keeps evicting after
    the free bytes are already under the budget."""
    released: list[str] = []

    def target(name: str, serial: int, key: object) -> SimpleNamespace:
        obj = SimpleNamespace(nbytes=100, serial=serial, pool_key=key, name=name)
        obj.release = lambda: released.append(name)
        return obj

    pool = TargetPool(ctx=None, budget=100)  # type: ignore[arg-type]
    owner = target("owner", 1, "desc-a")
    other = target("other", 2, "desc-b")
    sharer = target("sharer", 3, ("desc-c", 1))  # built on owner's depth buffer
    for obj in (owner, other, sharer):
        pool.free[obj.serial] = (obj.pool_key, obj)
    pool.end_frame()  # 300 free, budget 100: owner goes and takes sharer with it; 100 remain
    assert sorted(released) == ["owner", "sharer"]  # 'other' stays held
    assert pool.free_bytes() == 100


def test_a_gl_error_in_a_frame_is_an_error_not_an_image(renderer, monkeypatch):
    """A frame during which GL reported an error is not answered with its (wrong) image: with
    edited GLSL a DrawRefusedError naming the GL error (the API's 422 kind 'gl'), with the
    project's own shaders an internal error."""
    from server.render.passes import draw
    from server.render.renderer import DrawRefusedError

    real = draw.draw_screen

    def refused(frame, program):  # noqa: ANN001 - what GL does to a draw it refuses
        real(frame, program)
        frame.ctx.enable_direct(0xFFFF)  # glEnable of no capability: GL_INVALID_ENUM

    monkeypatch.setattr(draw, "draw_screen", refused)
    edited = sepia_scene(shaders={"post/sepia.frag": sepia_with("", "vec4(0.0)")})
    with pytest.raises(DrawRefusedError, match="GL_INVALID_ENUM"):
        renderer.render(edited)
    with pytest.raises(RuntimeError, match="GL_INVALID_ENUM"):
        renderer.render(sepia_scene())
    monkeypatch.undo()
    assert renderer.render(sepia_scene()).pixels.any()  # the next frame is clean


def test_the_probe_says_a_half_float_target_is_half_float(client):
    body = sepia_scene(hdr="rgba16f").model_dump(mode="json")
    r = client.post("/api/render?format=json-probe&x=3&y=3&target=color", json=body)
    assert r.status_code == 200 and r.json()["precision"] == "float16"
