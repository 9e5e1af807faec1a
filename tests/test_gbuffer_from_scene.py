"""The G-buffer as the scene pass's second output (render/lowering.py, _gbuffer_from_scene): a
single-sampled frame that needs both the scene and the G-buffer draws the mesh once, and its
G-buffer and image are byte for byte those of the G-buffer's draw of its own; a multisampled
scene, edited scene GLSL and a frame that needs only the G-buffer keep that draw."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

from server.pipeline import build_graph
from server.preset import Preset
from server.render.graph import FrameGraph
from server.render.plan import GBUFFER, SceneInfo
from server.render.target_pool import depends_on
from tests.conftest import PRESETS, SHADERS

SOBEL = {"technique": "sobel"}
# One preset per material (cel flat and smooth, Gooch, TF2, X-Toon), an HDR frame, and
# G-buffer readers other than Sobel (depth of field, the depth-aware ripple).
PRESET_NAMES = (
    "ink-sobel-part",
    "cel-two-tone-teapot",
    "gooch-stops-torus",
    "tf2-teapot",
    "xtoon-aerial-torus",
    "post-hdr-bloom-aces-teapot",
    "post-dof-teapot",
    "post-ripple-depth-aware",
)
# The project's own text as an override: the same GLSL, but "edited", so the G-buffer keeps its
# own draw (the path every frame took before).
SAME_TEXT = {"lib/scene.glsl": (SHADERS / "lib" / "scene.glsl").read_text()}
FLAT_FRAG = """#version 330 core
in vec3 v_normal;
out vec4 frag_color;
void main() { frag_color = vec4(0.8, 0.6, 0.4, 1.0); }
"""


def preset(name: str, samples: int = 1, **changes: Any) -> Preset:
    data = json.loads((PRESETS / f"{name}.json").read_text())
    if not any(e["technique"] == "sobel" for e in data.get("edges", [])):
        data["edges"] = [*data.get("edges", []), SOBEL]
    data.update({"size": [128, 128], "samples": samples, **changes})
    return Preset.model_validate(data)


def graph_of(p: Preset, asked: tuple[str, ...] = ("final",)) -> FrameGraph:
    return build_graph(
        p, SceneInfo(len(p.scene.lights), p.width, p.height, samples=p.samples), asked
    )


def folded(p: Preset, asked: tuple[str, ...] = ("final",)) -> bool:
    graph = graph_of(p, asked)
    scene = graph.node("color")
    if scene.attached is None:
        assert any(n.target == GBUFFER for n in graph.nodes)
        return False
    assert scene.attached.target == GBUFFER and scene.timer_name.endswith("+gbuffer")
    assert all(n.target != GBUFFER for n in graph.nodes)
    return True


def frame_and_gbuffer(renderer, p: Preset) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
    pixels = renderer.render(p, keep=("normal",)).pixels
    return pixels, renderer.read_float(renderer.last_targets[GBUFFER])


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_the_scene_pass_writes_the_gbuffer_its_own_draw_would(renderer, name: str) -> None:
    one = preset(name)
    assert folded(one)
    pixels, gbuffer = frame_and_gbuffer(renderer, one)
    # The same GLSL marked edited: the G-buffer drawn on its own, as before.
    apart = one.model_copy(update={"shaders": SAME_TEXT})
    assert not folded(apart)
    pixels_apart, gbuffer_apart = frame_and_gbuffer(renderer, apart)
    assert pixels.tobytes() == pixels_apart.tobytes()
    assert gbuffer.tobytes() == gbuffer_apart.tobytes()
    # Under MSAA the G-buffer keeps its own (single-sampled) draw: the same bytes.
    msaa = preset(name, samples=4)
    assert not folded(msaa)
    _, gbuffer_msaa = frame_and_gbuffer(renderer, msaa)
    assert gbuffer.tobytes() == gbuffer_msaa.tobytes()
    # The frame's other readers of the G-buffer saw the same: the image is the one asked alone.
    assert renderer.render(one).pixels.tobytes() == pixels.tobytes()


def test_ink_drawn_into_the_scene_leaves_the_gbuffer_as_the_scene_wrote_it(renderer) -> None:
    # Surface angle and the shell blend their ink into the scene's target (nobody asks for their
    # layers): those draws write the colour attachment only.
    edges = [{"technique": "surface_angle"}, {"technique": "shell"}, SOBEL]
    p = preset("cel-two-tone-teapot", edges=edges)
    assert folded(p)
    assert len(graph_of(p).node("color").draws) > 1
    pixels, gbuffer = frame_and_gbuffer(renderer, p)
    plain_scene = preset("cel-two-tone-teapot", edges=[SOBEL])
    assert gbuffer.tobytes() == frame_and_gbuffer(renderer, plain_scene)[1].tobytes()
    apart = p.model_copy(update={"shaders": SAME_TEXT})
    pixels_apart, gbuffer_apart = frame_and_gbuffer(renderer, apart)
    assert pixels.tobytes() == pixels_apart.tobytes()
    assert gbuffer.tobytes() == gbuffer_apart.tobytes()


@pytest.mark.parametrize("how", ["override", "stage"])
def test_an_edited_material_without_the_output_still_works(renderer, how: str) -> None:
    p = preset("cel-two-tone-teapot")
    if how == "override":
        edited = p.model_copy(update={"shaders": {"cel/cel.frag": FLAT_FRAG}})
    else:
        edited = p.model_copy(
            update={
                "shaders": {"my/flat.frag": FLAT_FRAG},
                "stages": {"cel/cel.frag": "my/flat.frag"},
            }
        )
    assert folded(p) and not folded(edited)
    pixels, gbuffer = frame_and_gbuffer(renderer, edited)
    assert gbuffer.tobytes() == frame_and_gbuffer(renderer, p)[1].tobytes()
    # The flat colour where the mesh is, Sobel's ink on its outline.
    colours = {tuple(c) for c in pixels.reshape(-1, 3).tolist()}
    assert (204, 153, 102) in colours and len(colours) > 2


def test_a_frame_that_needs_only_the_gbuffer_draws_only_it(renderer) -> None:
    p = preset("ink-sobel-part")
    assert not folded(p, ("normal",)) and not folded(p, ("sobel.edges",))
    assert [e["name"] for e in renderer.render(p, target="normal").passes] == ["gbuffer"]
    assert [e["name"] for e in renderer.render(p).passes] == ["color+gbuffer", "sobel"]
    # Nothing reads the G-buffer: the scene pass writes one target.
    assert not folded(p.model_copy(update={"edges": []}), ("final",))


def test_a_framebuffer_of_two_targets_goes_with_either() -> None:
    assert depends_on(("attached", (3, 7)), 3) and depends_on(("attached", (3, 7)), 7)
    assert depends_on(("in_place", 5), 5) and not depends_on(("in_place", 5), 6)
    assert not depends_on(("rect", 64, 64, "f4"), 64) and not depends_on(("desc", None), 1)


def test_a_project_material_changed_on_disk_without_the_output_is_refused(gl_ctx, tmp_path):
    """The project's own shaders can change on disk (a teacher editing shaders/cel/cel.frag):
    a material that no longer writes the G-buffer would leave a single-sampled frame's G-buffer
    cleared. Its link says so instead; a multisampled frame (its own G-buffer draw) renders."""
    import shutil

    from server.render.renderer import Renderer
    from server.render.shader_errors import ShaderBuildError

    shaders = tmp_path / "shaders"
    shutil.copytree(SHADERS, shaders)
    cel = shaders / "cel" / "cel.frag"
    cel.write_text(cel.read_text().replace("write_gbuffer(v_normal, v_view_depth);", ""))
    r = Renderer(gl_ctx, shaders, tmp_path / "meshes", tmp_path / "uploads", planner=build_graph)
    try:
        with pytest.raises(ShaderBuildError) as caught:
            r.render(preset("cel-two-tone-teapot"))
        assert [(e.file, e.stage) for e in caught.value.errors] == [("cel/cel.frag", "fragment")]
        assert "write_gbuffer(v_normal, v_view_depth)" in caught.value.errors[0].message
        assert r.render(preset("cel-two-tone-teapot", samples=4)).pixels.any()
    finally:
        r.cache.release()
    assert gl_ctx.error == "GL_NO_ERROR"
