"""A pass carries its whole state: every active uniform of its program is given by its plan
(the project's shaders) or reset to its declared value (edited ones), every GL state bit comes
from its plan, so a render cannot depend on what the worker drew before it."""

from __future__ import annotations

import numpy as np
import pytest

from server import techniques
from server.render import raw_gl
from server.render.binding import UnsetUniformError
from server.render.plan import ProgramSpec, ScreenPass
from server.targets import available_targets
from server.techniques.base import Technique
from server.techniques.post.stencil import SHAPES, effect_names

from .conftest import PRESETS
from .helpers import preset, switch_combinations

SIZE = [24, 20]  # not square: a swapped width and height shows


def render_everything(renderer, p) -> np.ndarray:
    """Every node of the graph runs: every target is asked for."""
    return renderer.render(p, keep=available_targets(p)).pixels


def entry_preset(tech: Technique, params, hdr: str = "off"):
    body: dict = {"size": SIZE, "samples": 1, "hdr": hdr}
    entry = {"technique": tech.name, "params": params.model_dump(mode="json")}
    if tech.kind == "material":
        body["material"] = entry
    elif tech.kind == "edge":
        body["edges"] = [entry]
    else:
        body["post"] = [entry]
    return preset(**body)


@pytest.mark.parametrize("name", sorted(techniques.REGISTRY))
def test_every_pass_of_every_switch_combination_binds_every_uniform(renderer, name):
    """The bind-time check refuses a project shader's active uniform that the plan leaves
    unset (UnsetUniformError); every technique over all its switches (and post effects on an
    HDR frame too, where some uniforms change) binds every pass of its graph."""
    tech = techniques.get(name)
    hdrs = ("off", "rgba16f") if tech.kind == "post" else ("off",)
    combos = switch_combinations(tech)
    assert combos
    for params in combos:
        for hdr in hdrs:
            render_everything(renderer, entry_preset(tech, params, hdr))


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_every_stencil_area_binds_with_every_effect(renderer, shape):
    """A stencil area of each shape with each effect: the effects are the registry's own
    techniques, so each is bound through the stencil as it is full-screen."""
    areas = [
        {"shape": shape, "value": i + 1, "effect": effect}
        for i, effect in enumerate(effect_names())
    ]
    for hdr in ("off", "rgba16f"):
        for start in range(0, len(areas), 8):  # at most 8 areas a stencil
            post = [{"technique": "stencil", "params": {"areas": areas[start : start + 8]}}]
            render_everything(renderer, preset(size=SIZE, samples=1, hdr=hdr, post=post))


def test_a_plan_that_leaves_a_uniform_unset_is_refused(renderer, monkeypatch):
    """sepia.frag's u_ceiling left out (the stencil's old hand-made sepia did: black on a fresh
    worker) is an error naming the uniform, not a frame that depends on the last sepia."""
    sepia = techniques.get("sepia")

    def forgetful(params, scene):
        step = sepia.build(params, scene)[0]
        return [ScreenPass(**{**step.__dict__, "uniforms": {"u_amount": 1.0}})]

    monkeypatch.setitem(
        techniques.REGISTRY, "sepia", Technique(**{**sepia.__dict__, "build": forgetful})
    )
    with pytest.raises(UnsetUniformError, match="u_ceiling"):
        renderer.render(preset(size=SIZE, post=[{"technique": "sepia"}]))


EDITED_SEPIA = """#version 330 core
#include "post/source.glsl"
in vec2 v_pixel;
uniform float u_amount;
uniform float u_ceiling;
uniform float u_gain = 0.25;  // declared initial value
uniform float u_extra;        // no initial value: zero
out vec4 frag_color;
void main() {
    frag_color = vec4(u_gain, u_extra, u_amount * u_ceiling * 0.5, 1.0);
}
"""


def test_an_edited_shaders_own_uniforms_start_from_their_declaration_each_frame(renderer):
    """Uniforms a user adds keep no value from an earlier frame: unset, they are the declared
    initial value (or zero) again, whatever the preset before set them to."""
    post = [{"technique": "sepia"}]
    plain = preset(size=SIZE, post=post, shaders={"post/sepia.frag": EDITED_SEPIA})
    fresh = renderer.render(plain).pixels
    assert fresh[5, 5].tolist() == [64, 0, 128]  # 0.25, 0, 0.5
    custom = plain.model_copy(update={"uniforms": {"u_gain": 1.0, "u_extra": 0.5}})
    assert renderer.render(custom).pixels[5, 5].tolist() == [255, 128, 128]
    assert np.array_equal(renderer.render(plain).pixels, fresh)


def poison(ctx) -> None:
    """Every piece of GL state a careless pass could leave behind."""
    import moderngl

    ctx.enable(moderngl.CULL_FACE | moderngl.BLEND | moderngl.DEPTH_TEST)
    ctx.cull_face = "front"
    ctx.front_face = "cw"
    ctx.depth_func = "0"  # never
    ctx.blend_func = moderngl.ZERO, moderngl.ONE
    ctx.polygon_offset = (4.0, 64.0)
    GL = raw_gl.gl()
    GL.glEnable(GL.GL_STENCIL_TEST)
    GL.glStencilFunc(GL.GL_NEVER, 7, 0xFF)
    GL.glStencilMask(0x00)
    GL.glEnable(GL.GL_SCISSOR_TEST)
    GL.glScissor(0, 0, 3, 3)
    GL.glColorMask(False, True, False, True)
    GL.glDepthMask(False)
    GL.glViewport(1, 1, 5, 5)


@pytest.mark.parametrize("name", sorted(p.stem for p in PRESETS.glob("*.json")))
def test_no_gl_state_survives_into_a_pass(renderer, name):
    """A frame after every GL state bit was set wrong is the frame on a clean context."""
    p = preset(**{**_json(PRESETS / f"{name}.json"), "size": [48, 40]})
    clean = renderer.render(p).pixels
    poison(renderer.ctx)
    assert np.array_equal(renderer.render(p).pixels, clean)


def _json(path) -> dict:
    import json

    return json.loads(path.read_text())


def test_a_program_spec_of_the_project_is_strict_and_an_edited_one_lenient(renderer):
    """What makes a program 'edited': an override of a file it is built from, or a stage
    redirected; only then are unset uniforms defaulted instead of refused."""
    from server.render.shader_source import ShaderFiles

    spec = ProgramSpec("post/screen_quad.vert", "post/sepia.frag")
    files = ShaderFiles(renderer.shaders_dir)
    info = renderer.cache.program_info(spec, files)
    assert not files.edited(info.files, spec.files())
    assert "post/source.glsl" in info.files  # includes count
    edited = ShaderFiles(renderer.shaders_dir, {"post/source.glsl": "#version 330 core\n"})
    assert edited.edited(info.files, spec.files())
    redirected = ShaderFiles(renderer.shaders_dir, stages={"post/sepia.frag": "my/x.frag"})
    assert redirected.edited(info.files, spec.files())


def test_an_unasked_ink_layer_is_drawn_into_the_scene(renderer):
    """A layer nobody asks for is drawn straight into the scene's multisampled target (timed
    as color+NAME): nothing but antialiased pixels differ from the layer composited over the
    scene, and asking for the layer gives the layer's own node back."""
    p = preset(size=[96, 80], edges=[{"technique": "shell"}])
    folded = renderer.render(p)
    assert [t["name"] for t in folded.passes] == ["color+shell"]
    layered = renderer.render(p, keep=["shell"])
    assert [t["name"] for t in layered.passes] == ["color", "shell"]
    differ = (np.abs(folded.pixels.astype(int) - layered.pixels.astype(int)) > 2).any(axis=2)
    assert differ.mean() < 0.02  # at most antialiased edge pixels
    ink = renderer.render(p, target="shell").pixels  # the layer over white, as before
    assert (ink < 128).all(axis=2).sum() > 100 and (ink == 255).all(axis=2).sum() > 1000
