"""The inspect bar: compare views and regress's pixel rule in JS, the loupe
and the pixel probe, per-pass GPU times, u_mouse / u_frame in the stream state, a new shader file
replacing a stage."""

from __future__ import annotations

import base64
import hashlib
import json
import os
from pathlib import Path

import httpx
import numpy as np

from server.regress import compare
from server.render.png import decode_png, encode_png

from .pageutil import open_app, wait_new_frame, wait_settled

SHOTS = os.environ.get("TOONLAB_INSPECT_SHOTS")  # a folder: save screenshots there

JS_COMPARE = """async ([a, b]) => {
  const { comparePixels, decodePng } = await import('/js/pixel-rule.js');
  const blob = (s) =>
    new Blob([Uint8Array.from(atob(s), (c) => c.charCodeAt(0))], { type: 'image/png' });
  const r = comparePixels(await decodePng(blob(a)), await decodePng(blob(b)));
  const rgb = new Uint8Array(r.total * 3);
  for (let i = 0, j = 0; i < r.diff.length; i += 4, j += 3) rgb.set(r.diff.subarray(i, i + 3), j);
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', rgb));
  const hex = [...digest].map((v) => v.toString(16).padStart(2, '0')).join('');
  return {
    differing: r.differing, total: r.total, max: r.maxChannelDiff, passed: r.passed, digest: hex,
  };
}"""


def _js_compare(page, actual: bytes, golden: bytes) -> dict:  # noqa: ANN001
    b64 = [base64.b64encode(x).decode() for x in (actual, golden)]
    return page.evaluate(JS_COMPARE, b64)


def _expect_same_as_regress(page, actual: bytes, golden: bytes) -> dict:  # noqa: ANN001
    js = _js_compare(page, actual, golden)
    py = compare(decode_png(actual), decode_png(golden))
    assert (js["differing"], js["total"], js["max"]) == (
        py.differing,
        py.total,
        py.max_channel_diff,
    )
    assert js["passed"] == py.passed()
    assert js["digest"] == hashlib.sha256(np.ascontiguousarray(py.diff_image).tobytes()).hexdigest()
    return js


def _shot(page, name: str) -> None:  # noqa: ANN001
    if SHOTS:
        Path(SHOTS).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(SHOTS) / f"{name}.png"))


def test_the_pages_difference_rule_is_regress_rule(page, server):
    open_app(page, server)
    # Channel offsets on both sides of the threshold (8/255 is the same, 9 differs).
    rng = np.random.default_rng(7)
    base = rng.integers(20, 230, size=(24, 32, 3), dtype=np.int16)
    offsets = rng.choice([0, 7, 8, -8, 9, -9, 30], size=base.shape)
    other = np.clip(base + offsets, 0, 255)
    a, b = (encode_png(x.astype(np.uint8)) for x in (other, base))
    js = _expect_same_as_regress(page, a, b)
    assert 0 < js["differing"] < js["total"]
    # A real render against its golden, the threshold moved: what `toonlab regress` would say.
    body = json.loads((server.presets_dir / "cel-two-tone-teapot.json").read_text())
    body["material"]["params"]["threshold"] = 0.55
    actual = httpx.post(f"{server.url}/api/render", json=body, timeout=60).content
    golden = httpx.get(f"{server.url}/api/presets/cel-two-tone-teapot/golden.png").content
    js = _expect_same_as_regress(page, actual, golden)
    assert js["differing"] > 0
    # Different sizes: every pixel differs, as in regress.
    small = encode_png(np.zeros((16, 16, 3), np.uint8))
    _expect_same_as_regress(page, small, golden)


def test_compare_with_another_target_the_golden_and_the_wipe(page, server):
    open_app(page, server, "ink-sobel-part")
    wait_settled(page)
    page.select_option("#compare-ref", "target:color")
    page.click("#inspect-bar [data-mode=diff]")
    page.wait_for_function("() => window.toonlab.inspect.compare.result !== null")
    result = page.evaluate("() => window.toonlab.inspect.compare.result")
    assert result["differing"] > 0 and result["total"] == 512 * 512  # the ink is the difference
    assert "px differ" in page.text_content("#compare-status")
    _shot(page, "compare-diff-color")
    # The golden of the preset, unedited: the frame on screen is what regress compares.
    page.select_option("#compare-ref", "golden")
    page.wait_for_function(
        "() => { const c = window.toonlab.inspect.compare;"
        " return c.result !== null && c.refKey.startsWith('golden'); }"
    )
    result = page.evaluate("() => window.toonlab.inspect.compare.result")
    assert result["passed"] and result["fraction"] <= 0.005
    # The wipe: dragging the divider moves it and does not orbit the camera.
    page.click("#inspect-bar [data-mode=wipe]")
    camera = page.evaluate("() => JSON.stringify(window.toonlab.doc.preset.scene.camera)")
    box = page.locator(".wipe-divider").bounding_box()
    frame = page.locator("#frame").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(frame["x"] + frame["width"] * 0.25, y, steps=4)
    page.mouse.up()
    wipe = page.evaluate("() => window.toonlab.inspect.compare.wipe")
    assert 0.2 < wipe < 0.3
    clip = page.evaluate("() => document.querySelector('.compare-ref').style.clipPath")
    assert clip.startswith("inset(0px 0px 0px 2") or clip.startswith("inset(0 0 0 2")
    assert page.evaluate("() => JSON.stringify(window.toonlab.doc.preset.scene.camera)") == camera
    _shot(page, "compare-wipe-golden")
    # Side by side: the two canvases next to each other, the same size.
    page.click("#inspect-bar [data-mode=side]")
    ref = page.locator(".compare-ref").bounding_box()
    frame = page.locator("#frame").bounding_box()
    assert ref["x"] >= frame["x"] + frame["width"] - 1 and abs(ref["width"] - frame["width"]) < 1
    _shot(page, "compare-side-saved")
    page.select_option("#compare-ref", "")
    assert page.locator(".compare-ref").is_hidden()
    assert page.console_errors == []


def test_loupe_shows_pixels_one_to_one_and_the_probe_reads_them(page, server):
    open_app(page, server, "cel-two-tone-teapot")
    wait_settled(page)
    page.select_option("#loupe-zoom", "8")
    assert page.locator(".loupe").is_visible()
    # The loupe's cell at its centre is the frame's pixel there, exactly (nearest-neighbour).
    same = page.evaluate(
        """() => { const l = window.toonlab.inspect.loupe; const [x, y] = l.pixelAt(132, 132);
        const a = l.ctx.getImageData(132, 132, 1, 1).data;
        const b = window.toonlab.preview.ctx.getImageData(x, y, 1, 1).data;
        return [x, y, [...a].slice(0, 3), [...b].slice(0, 3)]; }"""
    )
    assert same[2] == same[3], same
    # Dragging inside the loupe pans it (and leaves the camera alone).
    camera = page.evaluate("() => JSON.stringify(window.toonlab.doc.preset.scene.camera)")
    box = page.locator(".loupe").bounding_box()
    before = page.evaluate("() => window.toonlab.inspect.loupe.cx")
    page.mouse.move(box["x"] + 200, box["y"] + 128)
    page.mouse.down()
    page.mouse.move(box["x"] + 40, box["y"] + 128, steps=4)
    page.mouse.up()
    assert page.evaluate("() => window.toonlab.inspect.loupe.cx") == before + 160 / 8
    assert page.evaluate("() => JSON.stringify(window.toonlab.doc.preset.scene.camera)") == camera
    _shot(page, "loupe-8x")
    # The probe over the preview: the canvas's value, 0..255 and 0..1.
    frame = page.locator("#frame").bounding_box()
    page.mouse.move(frame["x"] + frame["width"] / 2, frame["y"] + frame["height"] / 2)
    last = page.evaluate("() => window.toonlab.inspect.probe.last")
    px = page.evaluate(
        "([x, y]) => [...window.toonlab.preview.ctx.getImageData(x, y, 1, 1).data].slice(0, 3)",
        [last["x"], last["y"]],
    )
    assert last["rgb"] == px and "8-bit" in last["text"]
    assert f"{px[0] / 255:.3f}" in page.text_content("#probe-readout")
    # The normal target: read as a vector, and a click asks the server for the float.
    seq = int(page.get_attribute("#preview", "data-seq"))
    page.select_option("#target-select", "normal")
    wait_new_frame(page, seq)
    cx, cy = frame["x"] + frame["width"] / 2, frame["y"] + frame["height"] / 2
    page.mouse.move(cx + 1, cy)
    assert "n = (" in page.text_content("#probe-readout")
    page.mouse.click(cx + 1, cy)
    page.wait_for_function("() => window.toonlab.inspect.probe.exact !== null")
    exact = page.evaluate("() => window.toonlab.inspect.probe.exact")
    assert exact["precision"] == "float32" and abs(np.linalg.norm(exact["normal"]) - 1) < 0.01
    assert "exact: n = (" in page.text_content("#probe-readout")
    assert page.console_errors == []


def test_pass_times_show_every_pass_of_the_frame(page, server):
    open_app(page, server, "ink-sobel-part")
    wait_settled(page)
    meta = page.evaluate("() => window.toonlab.preview.lastMeta")
    names = [p["name"] for p in meta["passes"]]
    assert names[:2] == ["color", "gbuffer"] and "sobel" in names
    assert all(p["ms"] >= 0 for p in meta["passes"])
    shown = page.eval_on_selector_all(
        "#pass-times [data-pass]", "els => els.map(e => e.dataset.pass)"
    )
    assert shown == names
    assert "render" in page.text_content("#pass-times")


def test_mouse_and_frame_go_up_and_a_new_file_replaces_a_stage(page, server):
    open_app(page, server, "cel-single-tone-teapot")
    wait_settled(page)
    # A new fragment stage for cel, from the page: a copy of cel/cel.frag to start with.
    page.click("#btn-new-file")
    page.fill("#new-file-path", "my/mouse.frag")
    page.select_option("#new-file-stage", "cel/cel.frag")
    page.click("#new-file-ok")
    page.wait_for_function("() => window.toonlab.editor.active === 'my/mouse.frag'")
    preset = page.evaluate("() => window.toonlab.doc.preset")
    assert preset["stages"] == {"cel/cel.frag": "my/mouse.frag"}
    assert preset["shaders"]["my/mouse.frag"].startswith("#version 330 core")
    # The new file paints the mouse (u_mouse) as colour: the render uses it.
    frag = (
        "#version 330 core\nuniform vec4 u_mouse;\nuniform int u_frame;\nout vec4 frag_color;\n"
        "void main() { frag_color = vec4(u_mouse.z > 0.0 ? 1.0 : 0.0, 0.0, "
        "float(u_frame > 0), 1.0); }\n"
    )
    seq = wait_settled(page)
    page.evaluate(
        "(t) => { const d = window.toonlab.doc; d.set(['shaders'],"
        " { ...d.preset.shaders, 'my/mouse.frag': t }, { origin: 'editor' }); }",
        frag,
    )
    seq = wait_new_frame(page, seq)
    frame = page.locator("#frame").bounding_box()
    cx, cy = frame["x"] + frame["width"] / 2, frame["y"] + frame["height"] / 2
    page.select_option("#compare-ref", "")  # nothing over the preview
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 5, cy, steps=2)
    state = page.evaluate("() => window.toonlab.stream.lastState")
    assert state["mouse"][2] > 0 and state["mouse"][0] > state["mouse"][2]  # held: zw positive
    assert state["frame"] > 0
    page.mouse.up()
    wait_settled(page)
    state = page.evaluate("() => window.toonlab.stream.lastState")
    assert state["mouse"][2] < 0 and state["mouse"][3] < 0  # released: zw negated
    assert page.get_attribute("#preview", "data-state") == "live"
    centre = page.evaluate(
        "() => { const c = window.toonlab.preview.canvas;"
        " return [...window.toonlab.preview.ctx.getImageData(c.width / 2, c.height / 2, 1, 1)"
        ".data].slice(0, 3); }"
    )
    assert centre == [0, 0, 255]  # released (z < 0), and u_frame > 0
    _shot(page, "new-file-stage")
    assert page.console_errors == []
