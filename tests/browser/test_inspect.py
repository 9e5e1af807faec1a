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

from server.image_compare import Tolerance, compare
from server.regress import Regression
from server.render.png import decode_png, encode_png

from .pageutil import open_app, wait_new_frame, wait_settled

SHOTS = os.environ.get("TOONLAB_INSPECT_SHOTS")  # a folder: save screenshots there
GOLDEN = Path(__file__).resolve().parents[1] / "golden"

# The page's comparison (web/js/image-rule.js) on two PNGs, by the tolerance the page would use
# for the preset `name` (its own, from the server) or the defaults. The digest is of its
# difference image with the largest run's yellow put back to red: regress's map.
JS_COMPARE = """async ([a, b, name]) => {
  const { compareImages, COLOURS } = await import('/js/image-rule.js');
  const { decodePng } = await import('/js/png-image.js');
  const { DEFAULT_TOLERANCE, presetTolerance } = await import('/js/tolerance.js');
  const own = name ? await presetTolerance(name) : null;
  const t = own ? own.tolerance : DEFAULT_TOLERANCE;
  const blob = (s) =>
    new Blob([Uint8Array.from(atob(s), (c) => c.charCodeAt(0))], { type: 'image/png' });
  const r = compareImages(await decodePng(blob(a)), await decodePng(blob(b)), t);
  const rgb = new Uint8Array(r.total * 3);
  let run = 0;
  for (let i = 0, j = 0; i < r.diff.length; i += 4, j += 3) {
    const px = [...r.diff.subarray(i, i + 3)];
    const yellow = px.every((v, c) => v === COLOURS.run[c]);
    if (yellow) run += 1;
    rgb.set(yellow ? COLOURS.differs : px, j);
  }
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', rgb));
  const hex = [...digest].map((v) => v.toString(16).padStart(2, '0')).join('');
  return {
    passed: r.passed, failed: r.failed.map((f) => f.criterion), differing: r.differing,
    total: r.total, largest_cluster: r.largestCluster, lowpass_peak: r.lowpassPeak,
    lowpass_fraction: r.lowpassFraction, pixel_fraction: r.pixelFraction,
    max_channel_diff: r.maxChannelDiff, run, digest: hex, tolerance: t,
    reason: own ? own.reason : '', problem: own ? own.problem : '', defaults: DEFAULT_TOLERANCE,
  };
}"""


def _js_compare(page, actual: bytes, golden: bytes, name: str = "") -> dict:  # noqa: ANN001
    b64 = [base64.b64encode(x).decode() for x in (actual, golden)]
    return page.evaluate(JS_COMPARE, [*b64, name])


def _failed_criteria(py, t: Tolerance) -> list[str]:  # noqa: ANN001
    """Which detectors failed, from regress's figures and limits (its reasons are words)."""
    failed = []
    if py.fraction > t.max_fraction:
        failed.append("fraction")
    elif py.largest_cluster > t.max_cluster:
        failed.append("cluster")
    if py.lowpass_peak > t.lowpass_peak:
        failed.append("lowpass_peak")
    if py.lowpass_fraction > t.lowpass_area:
        failed.append("lowpass_area")
    assert len(failed) == len(py.reasons), py.reasons
    return failed


def _expect_same_as_regress(page, actual: bytes, golden: bytes, name: str = "") -> dict:  # noqa: ANN001
    """The page's verdict, failed detectors and every figure are image_compare.compare's."""
    t, reason = Tolerance(), ""
    if name:  # the tolerance regress judges this preset by, and why
        t, reason = Regression(GOLDEN, GOLDEN, "test").preset_tolerance(name)
    js = _js_compare(page, actual, golden, name)
    assert js["defaults"] == Tolerance().as_dict()
    assert (js["tolerance"], js["reason"], js["problem"]) == (t.as_dict(), reason, "")
    a, b = decode_png(actual)[..., :3], decode_png(golden)[..., :3]
    py = compare(a, b, t)
    assert js["passed"] == py.passed, (js, py.reasons)
    assert js["failed"] == (["size"] if a.shape != b.shape else _failed_criteria(py, t))
    assert (js["differing"], js["total"]) == (py.differing, py.total)
    cluster = py.largest_cluster if py.largest_cluster >= 0 else None
    assert js["largest_cluster"] == cluster
    assert js["lowpass_peak"] == py.lowpass_peak
    assert js["lowpass_fraction"] == py.lowpass_fraction
    assert js["pixel_fraction"] == py.pixel_fraction
    assert js["max_channel_diff"] == py.max_channel_diff
    assert js["digest"] == hashlib.sha256(np.ascontiguousarray(py.diff_image).tobytes()).hexdigest()
    assert a.shape != b.shape or js["run"] == (cluster or 0)  # the largest run, in yellow
    return js


def _shot(page, name: str) -> None:  # noqa: ANN001
    if SHOTS:
        Path(SHOTS).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(SHOTS) / f"{name}.png"))


def _msaa_edge(offset: float, size: int = 384) -> np.ndarray:
    """A slanted edge, 4x4 supersampled (an MSAA resolve's blends), placed at `offset` px."""
    yy, xx = np.mgrid[0:size, 0:size]
    cover = np.zeros((size, size))
    for sy in range(4):
        for sx in range(4):
            cover += (xx + (sx + 0.5) / 4 - 0.3 * (yy + (sy + 0.5) / 4) > 150 + offset) / 16
    ink, paper = np.array([60, 80, 140]), np.array([230, 200, 150])
    return np.round(paper * (1 - cover[..., None]) + ink * cover[..., None]).astype(np.uint8)


def test_the_pages_difference_rule_is_regress_rule(page, server):
    open_app(page, server)
    golden_png = httpx.get(f"{server.url}/api/presets/cel-two-tone-teapot/golden.png").content
    golden = decode_png(golden_png)[..., :3]
    # Identical: nothing differs, nothing moved.
    js = _expect_same_as_regress(page, golden_png, golden_png)
    assert js["passed"] and js["differing"] == 0 and js["lowpass_peak"] == 0
    # An antialiased edge a pixel apart passes (the old per-pixel count failed it: 0.52 %).
    js = _expect_same_as_regress(page, encode_png(_msaa_edge(1.0)), encode_png(_msaa_edge(0.0)))
    assert js["passed"] and js["pixel_fraction"] > 0.005
    # A line taken away: a few pixels of the frame, but one run of 200 px.
    lined = golden.copy()
    lined[300, 100:300] = (20, 20, 20)
    js = _expect_same_as_regress(page, golden_png, encode_png(lined))
    assert "cluster" in js["failed"] and js["largest_cluster"] == 200 == js["run"]
    # A faint tint over the whole frame: no pixel past 8/255, the local mean moved everywhere.
    tint = np.clip(golden.astype(np.int16) + 6, 0, 255).astype(np.uint8)
    js = _expect_same_as_regress(page, encode_png(tint), golden_png)
    assert js["failed"] == ["lowpass_area"] and js["differing"] == 0
    # Per-pixel noise on both sides of 8/255, too many pixels: the fraction fails, no run counted.
    rng = np.random.default_rng(7)
    base = rng.integers(20, 230, size=(24, 32, 3), dtype=np.int16)
    other = np.clip(base + rng.choice([0, 7, 8, -8, 9, -9, 30], size=base.shape), 0, 255)
    js = _expect_same_as_regress(page, *(encode_png(x.astype(np.uint8)) for x in (other, base)))
    assert "fraction" in js["failed"] and js["largest_cluster"] is None
    # A preset with its own tolerance (post-dof-teapot: max_cluster 10, with its reason): a run
    # of 24 px the defaults allow fails it, as in regress.
    dof_png = (GOLDEN / "post-dof-teapot.png").read_bytes()
    dof = decode_png(dof_png)[..., :3]
    block = dof.copy()
    block[200:203, 250:258] = np.clip(dof[200:203, 250:258].astype(np.int16) + 40, 0, 255)
    assert _expect_same_as_regress(page, encode_png(block), dof_png)["passed"]
    js = _expect_same_as_regress(page, encode_png(block), dof_png, "post-dof-teapot")
    assert js["failed"] == ["cluster"] and js["tolerance"]["max_cluster"] == 10 and js["reason"]
    # A real render against its golden, the threshold moved: what `toonlab regress` would say.
    body = json.loads((server.presets_dir / "cel-two-tone-teapot.json").read_text())
    body["material"]["params"]["threshold"] = 0.55
    actual = httpx.post(f"{server.url}/api/render", json=body, timeout=60).content
    js = _expect_same_as_regress(page, actual, golden_png, "cel-two-tone-teapot")
    assert not js["passed"]
    # Different sizes fail outright, as in regress.
    small = encode_png(np.zeros((16, 16, 3), np.uint8))
    assert _expect_same_as_regress(page, small, golden_png)["failed"] == ["size"]


def test_compare_with_another_target_the_golden_and_the_wipe(page, server):
    open_app(page, server, "ink-sobel-part")
    wait_settled(page)
    page.select_option("#compare-ref", "target:color")
    page.click("#inspect-bar [data-mode=diff]")
    page.wait_for_function("() => window.toonlab.inspect.compare.result !== null")
    result = page.evaluate("() => window.toonlab.inspect.compare.result")
    assert result["differing"] > 0 and result["total"] == 512 * 512  # the ink is the difference
    status = page.text_content("#compare-status")  # the ink is gone: a long run, ink taken away
    assert status.startswith("fails as regress judges it: ") and "outside the other image" in status
    worker = "() => { const v = window.toonlab.inspect.compare.verdicts;"
    worker += " return [v.worker !== null, v.broken]; }"
    assert page.evaluate(worker) == [True, False]  # judged off the main thread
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


def test_compare_judges_by_the_presets_own_tolerance_and_a_broken_one_leaves_the_defaults(
    page, server
):
    asked = []
    page.on("request", lambda r: "golden-tolerance" in r.url and asked.append(r.url))
    open_app(page, server, "post-dof-teapot")
    wait_settled(page)
    page.select_option("#compare-ref", "golden")
    page.click("#inspect-bar [data-mode=diff]")
    page.wait_for_function(
        "() => { const c = window.toonlab.inspect.compare; return c.result !== null"
        " && c.refKey.startsWith('golden') && c.tolerance?.name === 'post-dof-teapot'; }"
    )
    page.wait_for_function(
        "() => document.querySelector('#compare-status').textContent.includes('own tolerance')"
    )
    result = page.evaluate("() => window.toonlab.inspect.compare.result")
    assert result["passed"] and result["largestCluster"] is not None
    status = page.text_content("#compare-status")
    _, reason = Regression(GOLDEN, GOLDEN, "test").preset_tolerance("post-dof-teapot")
    assert status.startswith("passes as regress judges it")
    assert f"this preset's own tolerance (max_cluster 10): {reason}" in status
    assert "red: outside, yellow: the largest run" in status
    assert len(asked) == 1  # once for the preset, not once a frame
    _shot(page, "compare-diff-own-tolerance")
    # An answer the page cannot use (a value of the wrong kind, a server error): the defaults,
    # and why; nothing breaks.
    answers = iter(
        [
            {
                "status": 200,
                "json": {"own": True, "overrides": {"max_cluster": "ten"}, "reason": "x"},
            },
            {"status": 200, "json": {"own": True, "overrides": {"channel": 8.7}, "reason": "x"}},
            {"status": 500, "body": "boom"},
        ]
    )
    page.route("**/golden-tolerance", lambda route: route.fulfill(**next(answers)))
    for words in (
        "tolerance max_cluster must be a finite number",
        "tolerance channel must be a whole number",  # as main's with_overrides (e7cfd1d)
        "HTTP 500",
    ):
        got = page.evaluate(
            """async () => { const m = await import('/js/tolerance.js');
            const t = await m.presetTolerance('post-dof-teapot');
            return [t.tolerance === m.DEFAULT_TOLERANCE, t.reason, t.problem]; }"""
        )
        assert got[:2] == [True, ""] and words in got[2]
    assert page.console_errors == [  # the browser's own line for the 500 above
        "Failed to load resource: the server responded with a status of 500 (Internal Server Error)"
    ]


def test_without_its_worker_the_page_judges_on_the_main_thread(page, server):
    page.route("**/js/verdict-worker.js", lambda route: route.fulfill(status=404, body=""))
    open_app(page, server, "cel-two-tone-teapot")
    wait_settled(page)
    page.select_option("#compare-ref", "golden")
    page.wait_for_function(
        "() => { const c = window.toonlab.inspect.compare;"
        " return c.result !== null && c.verdicts.broken; }"
    )
    assert page.evaluate("() => window.toonlab.inspect.compare.result.passed")
    assert page.text_content("#compare-status").startswith("passes as regress judges it")
    page.console_errors.clear()  # the browser's line for the refused worker script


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
