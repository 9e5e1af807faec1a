"""The page loads cleanly, shows everything on one screen, and the live preview answers changes."""

from __future__ import annotations

import httpx
import pytest

from .pageutil import (
    canvas_pixels,
    differs,
    doc_get,
    drag_slider,
    field,
    frame_seq,
    open_app,
    png_pixels,
    target_options,
    wait_new_frame,
    wait_settled,
)

REGIONS = (
    "#preset-list",
    "#controls",
    "#preview",
    "#frame",
    "#code .cm-host:not([hidden]) .cm-editor",
    "#tabs",
)


def test_page_loads_with_no_console_errors(page, server) -> None:
    open_app(page, server)
    page.wait_for_timeout(500)  # late errors: thumbnails, the first stream messages
    assert page.console_errors == []
    assert page.locator("#conn").get_attribute("data-state") == "live"
    # Every asset came from the app itself (no CDN): the vendored editor is served here.
    assert httpx.get(f"{server.url}/vendor/codemirror.js").status_code == 200


@pytest.mark.parametrize("size", [(1280, 800), (1920, 1080)])
def test_layout_fits_one_screen(page, server, size) -> None:
    width, height = size
    page.set_viewport_size({"width": width, "height": height})
    open_app(page, server)
    for selector in REGIONS:
        box = page.locator(selector).first.bounding_box()
        assert box and box["width"] > 40 and box["height"] > 20, selector
        assert box["x"] >= 0 and box["x"] + box["width"] <= width + 1, selector
        assert box["y"] >= 0 and box["y"] < height, selector
    frame = page.locator("#frame").bounding_box()
    assert frame["width"] >= 400 and frame["y"] + frame["height"] <= height
    # No page-level scrolling: it is one screen.
    assert page.evaluate("document.documentElement.scrollHeight") <= height


def test_picking_a_preset_shows_its_frame(page, server) -> None:
    seq = open_app(page, server)
    page.locator('#preset-list li[data-name="cel-three-tone-torus"]').click()
    page.wait_for_function("() => window.toonlab.doc.name === 'cel-three-tone-torus'")
    wait_new_frame(page, seq)
    wait_settled(page)
    assert page.url.endswith("#cel-three-tone-torus")
    assert page.locator("#doc-name").text_content() == "cel-three-tone-torus"
    # The live frame is the preset's own render, pixel for pixel.
    rest = httpx.get(f"{server.url}/api/presets/cel-three-tone-torus.png", timeout=30)
    shown = canvas_pixels(page)
    assert shown.shape == png_pixels(rest.content).shape
    assert not differs(shown, png_pixels(rest.content), min_fraction=0.0005)


def test_moving_a_slider_gives_a_new_different_frame(page, server) -> None:
    open_app(page, server)
    before = canvas_pixels(page)
    seq = frame_seq(page)
    drag_slider(page, "material.params.threshold", 0.8)  # below highlight_threshold (0.95)
    wait_new_frame(page, seq)
    wait_settled(page)
    assert 0.7 < doc_get(page, "material.params.threshold") < 0.9
    assert differs(before, canvas_pixels(page))
    assert page.locator("#doc-dirty").is_visible()
    latency = page.evaluate("window.toonlab.preview.stats.lastLatency")
    assert latency is not None and latency > 0
    assert page.locator("#stat-latency").text_content() != "–"


def test_a_drag_on_the_preview_orbits_the_camera(page, server) -> None:
    open_app(page, server)
    before = canvas_pixels(page)
    eye = doc_get(page, "scene.camera.eye")
    box = page.locator("#frame").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    seq = frame_seq(page)
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 120, y + 40, steps=10)
    page.mouse.up()
    wait_new_frame(page, seq)
    wait_settled(page)
    moved = doc_get(page, "scene.camera.eye")
    assert moved != eye
    # Orbiting keeps the distance to the target.
    target = doc_get(page, "scene.camera.target")
    dist = lambda e: sum((a - b) ** 2 for a, b in zip(e, target, strict=True)) ** 0.5  # noqa: E731
    assert abs(dist(moved) - dist(eye)) < 1e-3
    assert differs(before, canvas_pixels(page))
    # The camera controls show the new eye.
    shown = field(page, "scene.camera.eye").locator("input").first.input_value()
    assert abs(float(shown) - moved[0]) < 1e-3


def test_wheel_zooms_and_reset_restores(page, server) -> None:
    open_app(page, server)
    eye = doc_get(page, "scene.camera.eye")
    box = page.locator("#frame").bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    seq = frame_seq(page)
    page.mouse.wheel(0, 400)
    wait_new_frame(page, seq)
    wait_settled(page)
    zoomed = doc_get(page, "scene.camera.eye")
    assert sum(c * c for c in zoomed) > sum(c * c for c in eye)
    page.locator("#btn-reset-camera").click()
    page.wait_for_function(
        "(e) => JSON.stringify(window.toonlab.doc.preset.scene.camera.eye) === JSON.stringify(e)",
        arg=eye,
    )


def test_alt_drag_moves_the_light(page, server) -> None:
    open_app(page, server)
    before = canvas_pixels(page)
    light = doc_get(page, "scene.lights.0.direction")
    box = page.locator("#frame").bounding_box()
    seq = frame_seq(page)
    page.keyboard.down("Alt")
    page.mouse.move(box["x"] + box["width"] * 0.5, box["y"] + box["height"] * 0.5)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] * 0.1, box["y"] + box["height"] * 0.8, steps=6)
    page.mouse.up()
    page.keyboard.up("Alt")
    wait_new_frame(page, seq)
    wait_settled(page)
    moved = doc_get(page, "scene.lights.0.direction")
    assert moved != light
    assert abs(sum(c * c for c in moved) - 1) < 1e-3
    assert differs(before, canvas_pixels(page))


def test_pass_inspector_shows_other_targets(page, server) -> None:
    open_app(page, server)
    assert target_options(page)[:4] == ["final", "color", "normal", "depth"]
    final = canvas_pixels(page)
    seq = frame_seq(page)
    page.select_option("#target-select", "normal")
    wait_new_frame(page, seq)
    wait_settled(page)
    assert page.evaluate("window.toonlab.preview.lastMeta.target") == "normal"
    assert differs(final, canvas_pixels(page))
    assert not page.locator("#doc-dirty").is_visible()  # the target is a view, not the preset


def test_controls_come_from_each_techniques_schema(page, server) -> None:
    """Every parameter of every material technique gets a control of the right kind."""
    open_app(page, server)
    techniques = httpx.get(f"{server.url}/api/techniques").json()["techniques"]
    select = page.locator('[data-path="material"] select').first
    for tech in (t for t in techniques if t["kind"] == "material"):
        seq = frame_seq(page)
        select.select_option(label=tech["title"])
        page.wait_for_function(
            "(n) => window.toonlab.doc.preset.material.technique === n", arg=tech["name"]
        )
        schema = tech["params_schema"]
        for name, prop in schema["properties"].items():
            row = page.locator(f'[data-path="material.params.{name}"]').first
            assert row.count() == 1, f"{tech['name']}.{name} has no control"
            if prop.get("format") == "color":
                assert row.locator('input[type="color"]').count() == 1
            elif "enum" in prop:
                assert row.locator("select").count() == 1
            elif prop.get("type") == "boolean":
                assert row.locator('input[type="checkbox"]').count() == 1
            elif prop.get("type") in ("number", "integer") and "maximum" in prop:
                assert row.locator('input[type="range"]').count() == 1
        wait_new_frame(page, seq, timeout=30_000)
    assert [e for e in page.console_errors if "pageerror" in e] == []


def test_an_invalid_parameter_marks_its_control_and_keeps_the_image(page, server) -> None:
    open_app(page, server)
    good = canvas_pixels(page)
    # threshold above highlight_threshold (0.95): the model rejects it.
    field(page, "material.params.threshold").locator('input[type="number"]').fill("0.99")
    page.wait_for_function("() => document.querySelector('#preview').dataset.state === 'stale'")
    assert "highlight_threshold" in page.locator("#preview-status").text_content()
    assert page.locator("#controls .field.error, #controls .subgroup.error").count() >= 1
    assert not differs(good, canvas_pixels(page), min_fraction=0.0)
    seq = frame_seq(page)
    field(page, "material.params.threshold").locator('input[type="number"]').fill("0.6")
    wait_new_frame(page, seq)
    assert page.locator("#controls .error").count() == 0
    assert not page.locator("#preview-status").is_visible()


def test_list_of_records_from_refs_can_be_edited(page, server) -> None:
    """Gooch's gradient stops ($defs GradientStop in an array): rows, add, remove, live."""
    seq = open_app(page, server)
    page.locator('[data-path="material"] select').first.select_option("gooch")
    page.wait_for_function("() => window.toonlab.doc.preset.material.technique === 'gooch'")
    page.locator('[data-path="material.params.gradient"] select').select_option(label="stops")
    seq = wait_new_frame(page, seq)
    seq = wait_settled(page)
    stops = doc_get(page, "material.params.stops")
    assert len(stops) >= 2  # the technique's defaults, from GET /api/techniques
    rows = page.locator('[data-path^="material.params.stops."].field')
    assert rows.count() == len(stops)
    before = canvas_pixels(page)
    page.locator('[data-path="material.params.stops"] button', has_text="add").click()
    page.wait_for_function(
        "(n) => window.toonlab.doc.preset.material.params.stops.length === n", arg=len(stops) + 1
    )
    assert rows.count() == len(stops) + 1
    rows.nth(0).locator('input[type="color"]').fill("#ff0000")
    seq = wait_new_frame(page, seq)
    wait_settled(page)
    assert doc_get(page, "material.params.stops.0.color") == "#ff0000"
    assert differs(before, canvas_pixels(page))
    rows.nth(1).locator("button", has_text="×").click()
    page.wait_for_function(
        "(n) => window.toonlab.doc.preset.material.params.stops.length === n", arg=len(stops)
    )
