"""Inspecting a frame: per-pass GPU times, Shadertoy's u_mouse and
u_frame, stage replacement by a new file, the pixel probe and the golden image route."""

from __future__ import annotations

import json
import re
import shutil
from collections.abc import Iterator

import numpy as np
import pytest
from fastapi.testclient import TestClient

from server.api.app import create_app
from server.pipeline import build_graph
from server.preset import Preset
from server.regress import Regression
from server.render.plan import SceneInfo
from server.render.png import decode_png

from .conftest import GOLDEN, PRESETS, make_settings
from .helpers import ortho_sphere
from .streamutil import ORIGIN, URL, next_message, receive_frame, state, stream_app

# Writes mouse and frame into the colour, in 0..255 steps: readable back exactly.
PROBE_FRAG = """#version 330 core
uniform vec4 u_mouse;
uniform int u_frame;
out vec4 frag_color;
void main() {
    frag_color = vec4(u_mouse.x / 255.0, -u_mouse.w / 255.0, float(u_frame) / 255.0, 1.0);
}
"""


def inked_and_posted(size: int = 64) -> Preset:
    """Sobel edges (which need the G-buffer) and two post passes (blur, sepia)."""
    body = json.loads((PRESETS / "ink-sobel-part.json").read_text())
    post = json.loads((PRESETS / "post-blur-sepia-teapot.json").read_text())["post"]
    return Preset.model_validate({**body, "size": [size, size], "post": post})


def test_every_pass_has_a_gpu_time_named_by_its_target(renderer):
    p = inked_and_posted()
    graph = build_graph(p, SceneInfo(1, p.width, p.height, samples=p.samples))
    # After the base nodes (color, gbuffer, depth), a node per pass the final frame needs,
    # reported under the technique's target it belongs to (a layer's composite under the
    # layer's name); sobel's two inspector steps are drawn only when asked for.
    run = graph.needed(["final"])
    names = list(dict.fromkeys(n.timer_name or n.target for n in run if n in graph.nodes[3:]))
    assert names[0] == "sobel" and "sobel.edges" not in names and len(names) >= 3
    frame = renderer.render(p)
    assert [entry["name"] for entry in frame.passes] == ["color", "gbuffer", *names]
    # Asking for a step runs what it needs.
    frame = renderer.render(p, target="sobel.edges")
    assert [entry["name"] for entry in frame.passes] == ["gbuffer", "sobel.edges"]
    for entry in frame.passes:
        assert isinstance(entry["ms"], float) and entry["ms"] >= 0.0, entry
    # An intermediate target runs only what it needs: the G-buffer alone for the normals.
    frame = renderer.render(p, target="normal")
    assert [entry["name"] for entry in frame.passes] == ["gbuffer"]


def test_u_mouse_and_u_frame_reach_the_pass(renderer):
    p = ortho_sphere({"mode": "single"}, size=32).model_copy(
        update={"shaders": {"cel/cel.frag": PROBE_FRAG}}
    )
    img = renderer.render(p, mouse=(40.0, 3.0, 12.0, -7.0), frame_index=9).pixels
    assert img[16, 16].tolist() == [40, 7, 9]  # the sphere: the material's fragment stage
    assert renderer.render(p).pixels[16, 16].tolist() == [0, 0, 0]  # defaults: zeros


def test_a_stage_is_built_from_a_new_file(renderer):
    # The new file exists only in the preset's shaders map; `stages` points cel's fragment
    # stage at it.
    p = ortho_sphere({"mode": "single"}, size=32)
    p = Preset.model_validate(
        {
            **p.model_dump(mode="json"),
            "shaders": {"my/bands.frag": PROBE_FRAG},
            "stages": {"cel/cel.frag": "my/bands.frag"},
        }
    )
    img = renderer.render(p, mouse=(200.0, 0.0, 0.0, 0.0)).pixels
    assert img[16, 16].tolist() == [200, 0, 0]


@pytest.fixture(scope="module")
def app(tmp_path_factory) -> Iterator[TestClient]:
    with stream_app(tmp_path_factory.mktemp("inspect")) as c:
        yield c


def test_render_answers_each_pass_time_in_a_header(app):
    r = app.post("/api/render", json=inked_and_posted().model_dump(mode="json"))
    assert r.status_code == 200, r.text
    passes = json.loads(r.headers["x-pass-ms"])
    assert [e["name"] for e in passes][:2] == ["color", "gbuffer"]
    assert "sobel" in [e["name"] for e in passes] and passes[-1]["name"] == "sepia"
    assert all(e["ms"] >= 0.0 for e in passes)


def test_stream_frames_carry_pass_times_and_take_mouse_and_frame(app):
    body = ortho_sphere({"mode": "single"}, size=32).model_dump(mode="json")
    body["shaders"] = {"cel/cel.frag": PROBE_FRAG}
    with app.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        message = {"type": "state", "seq": 1, "preset": body, "mouse": [10, 2, 4, -5], "frame": 3}
        ws.send_text(json.dumps(message))
        meta, img = receive_frame(ws)
        assert [e["name"] for e in meta["passes"]] == ["color"]
        assert meta["passes"][0]["ms"] >= 0.0
        assert img[16, 16].tolist() == [10, 5, 3]
        ws.send_text(json.dumps({"type": "ack", "seq": 1, "frame": meta["frame"]}))
        for seq, extra, field in (
            (2, {"mouse": [1, 2, 3]}, "mouse"),
            (3, {"mouse": [1, 2, 3, "4"]}, "mouse"),
            (4, {"frame": -1}, "frame"),
            (5, {"frame": 1.5}, "frame"),
        ):
            ws.send_text(json.dumps(state(seq, **extra)))
            err = next_message(ws)
            assert (err["type"], err["status"], err["seq"]) == ("error", 422, seq)
            assert err["detail"][0]["loc"] == [field]


def test_stages_are_checked_by_field(app):
    body = ortho_sphere({"mode": "single"}, size=32).model_dump(mode="json")
    for stages in ({"cel/cel.frag": "my/bands.vert"}, {"cel/cel.frag": "../x.frag"}):
        r = app.post("/api/render", json={**body, "stages": stages})
        assert r.status_code == 422, r.text
        assert r.json()["detail"]["errors"][0]["loc"][:2] == ["body", "stages"]
    # A replacement that names no file is a shader error naming that file.
    r = app.post("/api/render", json={**body, "stages": {"cel/cel.frag": "my/none.frag"}})
    assert r.status_code == 422
    assert r.json()["detail"]["errors"][0]["file"] == "my/none.frag"


def test_probe_answers_raw_values(app):
    body = ortho_sphere({"mode": "single"}, size=64).model_dump(mode="json")
    url = "/api/render?format=json-probe&x=32&y=32&target="
    normal = app.post(url + "normal", json=body)
    assert normal.status_code == 200, normal.text
    n = normal.json()
    assert n["precision"] == "float32" and (n["x"], n["y"]) == (32, 32)
    # The sphere's centre faces the orthographic camera: n = (0, 0, 1) in view space.
    assert np.allclose(n["normal"], [0.0, 0.0, 1.0], atol=0.05)
    depth = app.post(url + "depth", json=body).json()
    # The eye is 5 from the centre, the front at 1: 4 scene units, stored as (4 - near) /
    # (far - near) of the default planes.
    assert 3.95 < depth["view_depth"] < 4.05
    assert depth["depth"] == pytest.approx((depth["view_depth"] - 0.05) / 49.95)
    final = app.post(url + "final", json=body).json()
    assert final["precision"] == "8-bit"
    png = decode_png(app.post("/api/render", json=body).content)
    assert np.allclose(np.array(final["rgba"][:3]) * 255.0, png[32, 32], atol=0.01)


def test_probe_refuses_pixels_outside_the_image_by_name(app):
    body = ortho_sphere({"mode": "single"}, size=64).model_dump(mode="json")
    for query, field in (("x=64&y=0", "x"), ("x=0", "y"), ("x=-1&y=0", "x")):
        r = app.post(f"/api/render?format=json-probe&{query}", json=body)
        assert r.status_code == 422, r.text
        assert r.json()["detail"]["errors"][0]["loc"] == ["query", field]
    r = app.post("/api/render?format=jpeg", json=body)
    assert r.status_code == 422 and r.json()["detail"]["errors"][0]["loc"] == ["query", "format"]


def test_golden_route_serves_the_regress_golden(app):
    r = app.get("/api/presets/cel-two-tone-teapot/golden.png")
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
    assert r.content == (GOLDEN / "cel-two-tone-teapot.png").read_bytes()
    missing = app.get("/api/presets/no-such-preset/golden.png")
    assert missing.status_code == 404 and missing.json()["detail"]["error"] == "not_found"
    assert app.get("/api/presets/..%2Fx/golden.png").status_code in (404, 422)
    assert app.put("/api/presets/cel-two-tone-teapot/golden.png").status_code == 405


def test_golden_tolerance_route_serves_regress_tolerance_and_names_a_broken_file(tmp_path):
    golden = tmp_path / "golden"
    golden.mkdir()
    shutil.copy(GOLDEN / "post-dof-teapot.tolerance.json", golden)
    (golden / "a.tolerance.json").write_text('{"tolerance": {"max_cluster": 5}}')  # no reason
    (golden / "b.tolerance.json").write_text("{not json")
    (golden / "c.tolerance.json").write_text('{"reason": "r", "tolerance": {"sigma": Infinity}}')
    (golden / "d.tolerance.json").mkdir()
    # Not entered: nothing here reaches the worker, so none is started.
    c = TestClient(
        create_app(make_settings(tmp_path, golden_dir=golden)), base_url="http://127.0.0.1:8000"
    )
    own = c.get("/api/presets/post-dof-teapot/golden-tolerance")
    assert own.status_code == 200, own.text
    expected_reason = Regression(GOLDEN, GOLDEN, "test").preset_tolerance("post-dof-teapot")[1]
    assert own.json() == {
        "name": "post-dof-teapot",
        "own": True,
        "overrides": {"max_cluster": 10},
        "reason": expected_reason,
        "problem": None,
    }
    none = c.get("/api/presets/cel-two-tone-teapot/golden-tolerance").json()
    assert [none[k] for k in ("own", "overrides", "reason", "problem")] == [False, {}, "", None]
    for name, words in (
        ("a", 'needs a "reason"'),
        ("b", "b.tolerance.json: not JSON ("),
        ("c", "c.tolerance.json: not JSON (Infinity: a tolerance is a finite number"),
        ("d", "d.tolerance.json: cannot read it: Is a directory"),  # not taken for no tolerance
    ):
        broken = c.get(f"/api/presets/{name}/golden-tolerance")
        assert broken.status_code == 200 and not broken.json()["own"]
        assert words in broken.json()["problem"]
        with pytest.raises(ValueError, match=re.escape(words)):
            Regression(golden, golden, "test").preset_tolerance(name)  # regress's own words
    assert c.get("/api/presets/..%2Fx/golden-tolerance").status_code in (404, 422)
