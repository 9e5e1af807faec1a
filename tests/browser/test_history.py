"""Undo and redo on the page: Ctrl+Z outside the editor restores document state (never a
focused field's own text undo), one step per gesture (a whole slider drag, a whole orbit), the
preview follows (it equals the REST render of the restored state), a value the server rejected
shows its error again when returned to, edge-list reorders undo, the GLSL editor keeps its own
undo, and the History menu lists the steps and jumps to one."""

from __future__ import annotations

import json

import httpx

from .pageutil import (
    canvas_pixels,
    differs,
    doc_get,
    drag_slider,
    field,
    open_app,
    png_pixels,
    target_options,
    wait_settled,
)

EDGES = '.tech-list[data-path="edges"]'


def rest_render(page, server) -> bytes:  # noqa: ANN001
    """The server's render of the page's current document, through POST /api/render."""
    preset = page.evaluate("() => window.toonlab.doc.preset")
    r = httpx.post(
        f"{server.url}/api/render", params={"target": "final", "time": 0}, json=preset, timeout=60
    )
    assert r.status_code == 200, r.text
    return r.content


def assert_preview_is_rest_render(page, server) -> None:  # noqa: ANN001
    wait_settled(page)
    assert page.get_attribute("#preview", "data-state") == "live"
    shown = canvas_pixels(page)
    assert not differs(png_pixels(rest_render(page, server)), shown, min_fraction=0.0005)


def steps(page) -> list[str]:  # noqa: ANN001
    return page.evaluate("() => window.toonlab.history.steps.map((s) => s.label)")


def history_index(page) -> int:  # noqa: ANN001
    return page.evaluate("() => window.toonlab.history.index")


def number_box(page, path: str):  # noqa: ANN001, ANN201
    return field(page, path).locator('input[type="number"]')


def test_ctrl_z_after_a_slider_drag_restores_the_value_not_a_fields_text(page, server) -> None:
    open_app(page, server)
    before = canvas_pixels(page)
    threshold = doc_get(page, "material.params.threshold")
    lit = doc_get(page, "material.params.lit_color")
    drag_slider(page, "material.params.threshold", 0.15)
    dragged = doc_get(page, "material.params.threshold")
    assert dragged != threshold
    wait_settled(page)
    assert differs(before, canvas_pixels(page))
    # A whole drag is one step.
    assert len(steps(page)) == 1
    assert steps(page)[0].startswith(f"threshold {threshold} → ")

    # The focus in another number field (the reported case: the browser's field undo changed
    # ramp_texels, inert in this mode now, so a text field stands in): Ctrl+Z is the page's,
    # and undoes the drag.
    hex_box = field(page, "material.params.lit_color").locator("input.hex")
    hex_box.click()
    page.keyboard.press("Control+z")
    page.wait_for_function(
        "(v) => window.toonlab.doc.preset.material.params.threshold === v", arg=threshold
    )
    assert doc_get(page, "material.params.lit_color") == lit
    assert number_box(page, "material.params.threshold").input_value() == str(threshold)
    slider = field(page, "material.params.threshold").locator('input[type="range"]')
    assert float(slider.input_value()) == threshold
    assert not page.locator("#doc-dirty").is_visible()  # back to the saved state
    assert_preview_is_rest_render(page, server)
    assert not differs(before, canvas_pixels(page), min_fraction=0.0005)

    # Redo (Ctrl+Shift+Z and Ctrl+Y) gives the dragged value back.
    page.keyboard.press("Control+Shift+z")
    page.wait_for_function(
        "(v) => window.toonlab.doc.preset.material.params.threshold === v", arg=dragged
    )
    page.keyboard.press("Control+z")
    page.keyboard.press("Control+y")
    page.wait_for_function(
        "(v) => window.toonlab.doc.preset.material.params.threshold === v", arg=dragged
    )
    assert_preview_is_rest_render(page, server)
    assert page.console_errors == []


def test_returning_to_a_rejected_value_shows_its_error_again(page, server) -> None:
    """The page's own field rules now keep such values from being sent from a control; a value
    the server refuses can still enter the history (an edit another way, here a document edit
    as a control makes it), and undoing back to it renders it again and shows its error."""
    open_app(page, server, "cel-lake-ramp-teapot")

    def edit(value: int) -> None:
        page.evaluate(
            "(v) => window.toonlab.doc.set(['material', 'params', 'highlight_texels'], v,"
            " { origin: 'controls' })",
            value,
        )

    saved = doc_get(page, "material.params.highlight_texels")
    edit(20)  # at or above ramp_texels: the server refuses it
    page.wait_for_function("() => document.querySelector('#preview').dataset.state === 'stale'")
    status = page.locator("#preview-status")
    assert "highlight_texels" in status.text_content()
    page.wait_for_timeout(900)  # past the history's merge window: a step of its own
    edit(2)
    page.wait_for_function("() => document.querySelector('#preview').dataset.state === 'live'")
    assert len(steps(page)) == 2

    page.locator("#preview").focus()
    page.keyboard.press("Control+z")  # back to 20: rendered again, refused again, said so
    page.wait_for_function("() => document.querySelector('#preview').dataset.state === 'stale'")
    assert doc_get(page, "material.params.highlight_texels") == 20
    assert status.is_visible()
    assert "highlight_texels" in status.text_content()

    page.keyboard.press("Control+z")  # back to the saved value: live, the error gone
    assert doc_get(page, "material.params.highlight_texels") == saved
    assert_preview_is_rest_render(page, server)
    assert not status.is_visible()


def test_an_orbit_is_one_step_and_undo_restores_the_camera_exactly(page, server) -> None:
    open_app(page, server)
    eye = doc_get(page, "scene.camera.eye")
    before = canvas_pixels(page)
    frame = page.locator("#frame").bounding_box()
    page.mouse.move(frame["x"] + 100, frame["y"] + 120)
    page.mouse.down()
    page.mouse.move(frame["x"] + 220, frame["y"] + 90, steps=12)
    page.mouse.up()
    wait_settled(page)
    assert doc_get(page, "scene.camera.eye") != eye
    assert steps(page) == ["camera view"]
    # The wheel zooms: quick notches are one more step.
    page.mouse.move(frame["x"] + 200, frame["y"] + 200)
    for _ in range(3):
        page.mouse.wheel(0, 100)
    page.wait_for_function("() => window.toonlab.history.steps.length === 2")
    page.wait_for_timeout(100)
    assert len(steps(page)) == 2

    page.keyboard.press("Control+z")
    page.keyboard.press("Control+z")
    page.wait_for_function(
        "(e) => JSON.stringify(window.toonlab.doc.preset.scene.camera.eye) === JSON.stringify(e)",
        arg=eye,
    )
    assert_preview_is_rest_render(page, server)
    assert not differs(before, canvas_pixels(page), min_fraction=0.0005)


def test_edge_list_add_and_reorder_undo_and_redo(page, server) -> None:
    open_app(page, server, "gooch-part-red")
    assert doc_get(page, "edges") == []
    for name in ["explicit_edges", "sobel"]:
        count = page.locator(f"{EDGES} .tech-entry").count()
        page.locator(f"{EDGES} select.tech-pick").select_option(name)
        page.locator(f"{EDGES} button.tech-add").click()
        page.locator(f"{EDGES} .tech-entry").nth(count).wait_for()
    page.locator(f'{EDGES} .tech-entry[data-path="edges.0"] button[data-action="down"]').click()
    page.wait_for_function("() => window.toonlab.doc.preset.edges[0].technique === 'sobel'")
    assert steps(page) == [
        "edges: added explicit_edges",
        "edges: added sobel",
        "edges: moved explicit_edges down",
    ]
    wait_settled(page)
    moved = canvas_pixels(page)

    page.locator("#btn-undo").click()
    page.wait_for_function(
        "() => window.toonlab.doc.preset.edges.map((e) => e.technique).join() ==="
        " 'explicit_edges,sobel'"
    )
    names = page.locator(f"{EDGES} .tech-entry").evaluate_all(
        "els => els.map((e) => e.dataset.technique)"
    )
    assert names == ["explicit_edges", "sobel"]
    assert "sobel" in target_options(page)
    assert_preview_is_rest_render(page, server)

    # The History menu: every step, the current one marked; a click jumps there.
    page.locator("#btn-history").click()
    items = page.locator("#history-panel .history-step")
    assert items.count() == 4
    assert items.nth(0).text_content().endswith("opened gooch-part-red")
    assert items.nth(2).get_attribute("aria-current") == "step"
    items.nth(0).click()
    page.wait_for_function("() => window.toonlab.doc.preset.edges.length === 0")
    assert page.locator(f"{EDGES} .tech-entry").count() == 0
    assert not page.locator("#doc-dirty").is_visible()
    page.locator("#history-panel .history-step").nth(3).click()
    page.wait_for_function("() => window.toonlab.doc.preset.edges[0].technique === 'sobel'")
    assert history_index(page) == 3
    wait_settled(page)
    assert not differs(moved, canvas_pixels(page), min_fraction=0.0005)
    page.keyboard.press("Escape")
    assert page.locator("#history-panel").is_hidden()


def test_the_editor_keeps_its_own_undo_and_loading_starts_a_new_history(page, server) -> None:
    open_app(page, server)
    path = page.evaluate("() => window.toonlab.editor.active")
    original = page.evaluate("(p) => window.toonlab.editor.getText(p)", path)
    drag_slider(page, "material.params.threshold", 0.3)
    threshold = doc_get(page, "material.params.threshold")
    page.locator(f'.cm-host[data-path="{path}"] .cm-content').click()
    page.keyboard.press("Control+End")
    page.keyboard.type("\n// typed")
    page.wait_for_function(
        "(p) => (window.toonlab.doc.preset.shaders[p] || '').includes('// typed')", arg=path
    )
    page.keyboard.press("Control+z")  # inside the editor: the editor's undo, not the page's
    page.wait_for_function(
        "(p) => !window.toonlab.editor.getText(p).includes('// typed')", arg=path
    )
    assert doc_get(page, "material.params.threshold") == threshold
    page.wait_for_function("(p) => !(p in window.toonlab.doc.preset.shaders)", arg=path)
    assert page.evaluate("(p) => window.toonlab.editor.getText(p)", path) == original
    assert len(steps(page)) == 1

    # Another preset: a new history (the edit is discarded when asked).
    page.locator('#preset-list li[data-name="cel-three-tone-torus"]').click()
    page.locator("#dlg-confirm-ok").click()
    page.wait_for_function("() => window.toonlab.doc.name === 'cel-three-tone-torus'")
    assert steps(page) == []
    assert page.locator("#btn-undo").is_disabled()


def test_undone_state_is_what_save_writes(page, server) -> None:
    name = "cel-two-tone-teapot"  # lit colour, threshold and method all act in two-tone
    target = server.presets_dir / f"{name}.json"
    original = target.read_text()
    try:
        open_app(page, server, name)
        assert json.loads(original)["material"]["params"]["lit_color"] != "#00ff00"
        hex_box = field(page, "material.params.lit_color").locator("input.hex")
        hex_box.fill("#00ff00")
        number_box(page, "material.params.threshold").click()
        number_box(page, "material.params.threshold").fill("0.3")
        page.keyboard.press("Control+z")  # the threshold
        page.wait_for_function("() => window.toonlab.doc.preset.material.params.threshold !== 0.3")
        assert doc_get(page, "material.params.lit_color") == "#00ff00"
        page.keyboard.press("Control+s")
        page.locator("#doc-dirty").wait_for(state="hidden")
        written = json.loads(target.read_text())["material"]["params"]
        assert written["lit_color"] == "#00ff00"
        assert written["threshold"] == json.loads(original)["material"]["params"]["threshold"]

        # A select: one step, undone to the saved option, the menu showing it.
        select = field(page, "material.params.method").locator("select")
        before = select.input_value()
        select.select_option(label="texture" if "conditional" in before else "conditional")
        page.wait_for_function(
            "() => window.toonlab.history.steps.at(-1)?.label.startsWith('method')"
        )
        page.keyboard.press("Control+z")
        page.wait_for_function("() => !window.toonlab.doc.dirty")
        assert select.input_value() == before
    finally:
        target.write_text(original)
