"""Work is not lost: unsaved edits (parameters, camera, shader text) survive a reload and are
offered back (Restore / Discard); an edit made just before clicking another preset (within the
editor's 250 ms debounce) makes the switch ask instead of being dropped."""

from __future__ import annotations

from .pageutil import canvas_pixels, differs, doc_get, field, open_app, png_pixels, wait_settled
from .test_history import rest_render

PRESET = "cel-two-tone-teapot"
KEY = f"toonlab.unsaved.{PRESET}"


def stored(page) -> dict | None:  # noqa: ANN001
    return page.evaluate("(k) => JSON.parse(localStorage.getItem(k) || 'null')", KEY)


def type_in_editor(page, text: str) -> str:  # noqa: ANN001
    path = page.evaluate("() => window.toonlab.editor.active")
    page.locator(f'.cm-host[data-path="{path}"] .cm-content').click()
    page.keyboard.press("Control+End")
    page.keyboard.type(text)
    return path


def orbit(page) -> None:  # noqa: ANN001
    frame = page.locator("#frame").bounding_box()
    page.mouse.move(frame["x"] + 100, frame["y"] + 120)
    page.mouse.down()
    page.mouse.move(frame["x"] + 200, frame["y"] + 100, steps=6)
    page.mouse.up()


def test_a_reload_offers_the_unsaved_edits_back_and_restores_them(page, server) -> None:
    open_app(page, server)
    field(page, "material.params.threshold").locator('input[type="number"]').fill("0.3")
    orbit(page)
    eye = doc_get(page, "scene.camera.eye")
    # Typed just before the reload, still inside the editor's debounce: kept too.
    path = type_in_editor(page, "\n// kept across the reload")
    page.reload()
    open_app(page, server)
    dialog = page.locator("#dlg-restore")
    dialog.wait_for(state="visible")
    text = dialog.text_content()
    assert PRESET in text and "parameters" in text and "camera" in text and "shader text" in text
    # Until answered, the saved preset is shown and the draft stays as it was.
    assert doc_get(page, "material.params.threshold") == 0.5
    page.locator("#dlg-restore-ok").click()
    page.wait_for_function("() => window.toonlab.doc.preset.material.params.threshold === 0.3")
    assert doc_get(page, "scene.camera.eye") == eye
    page.wait_for_function(
        "(p) => window.toonlab.editor.getText(p).includes('// kept across the reload')", arg=path
    )
    assert "// kept across the reload" in doc_get(page, "shaders")[path]
    assert page.locator("#doc-dirty").is_visible()
    number = field(page, "material.params.threshold").locator('input[type="number"]')
    assert number.input_value() == "0.3"
    wait_settled(page)
    assert not differs(png_pixels(rest_render(page, server)), canvas_pixels(page), 0.0005)
    # The restore is one step: undo goes back to the saved preset.
    assert page.evaluate("() => window.toonlab.history.steps.map((s) => s.label)") == [
        "restored unsaved edits"
    ]
    page.locator("#preview").focus()
    page.keyboard.press("Control+z")
    page.wait_for_function("() => window.toonlab.doc.preset.material.params.threshold === 0.5")
    page.wait_for_function(
        "(p) => !window.toonlab.editor.getText(p).includes('// kept across the reload')", arg=path
    )
    page.locator("#doc-dirty").wait_for(state="hidden")
    page.wait_for_function("(k) => localStorage.getItem(k) === null", arg=KEY)
    assert page.console_errors == []


def test_discard_forgets_the_edits_and_a_save_clears_them(page, server) -> None:
    open_app(page, server)
    field(page, "material.params.threshold").locator('input[type="number"]').fill("0.35")
    page.wait_for_function("(k) => localStorage.getItem(k) !== null", arg=KEY)
    assert stored(page)["preset"]["material"]["params"]["threshold"] == 0.35
    page.reload()
    open_app(page, server)
    page.locator("#dlg-restore").wait_for(state="visible")
    page.locator("#dlg-restore-discard").click()
    assert stored(page) is None
    assert doc_get(page, "material.params.threshold") == 0.5
    assert not page.locator("#doc-dirty").is_visible()
    page.reload()
    open_app(page, server)
    page.wait_for_timeout(300)
    assert page.locator("#dlg-restore").count() == 0 or page.locator("#dlg-restore").is_hidden()

    # Edits back to the saved state leave nothing to keep.
    box = field(page, "material.params.threshold").locator('input[type="number"]')
    box.fill("0.4")
    page.wait_for_function("(k) => localStorage.getItem(k) !== null", arg=KEY)
    box.fill("0.5")
    page.wait_for_function("(k) => localStorage.getItem(k) === null", arg=KEY)


def test_a_shader_edit_just_before_clicking_another_preset_is_not_dropped(page, server) -> None:
    open_app(page, server)
    path = page.evaluate("() => window.toonlab.editor.active")
    # A keystroke and, in the same moment (well inside 300 ms and the editor's 250 ms
    # debounce), a click on another preset: the switch must ask even though the edit is not in
    # the document yet, or loading the other preset would drop it.
    page.evaluate(
        """(p) => {
          const view = window.toonlab.editor.tabs.get(p).view;
          view.dispatch({ changes: { from: view.state.doc.length, insert: "\\n// just typed" } });
          document.querySelector('#preset-list li[data-name="cel-three-tone-torus"]').click();
        }""",
        path,
    )
    page.locator("#dlg-confirm").wait_for(state="visible")
    page.locator("#dlg-confirm button[value=cancel]").click()
    assert doc_get(page, "name") == PRESET
    assert "// just typed" in doc_get(page, "shaders")[path]
    assert page.locator("#doc-dirty").is_visible()
    assert page.evaluate("(p) => window.toonlab.editor.getText(p)", path).endswith("// just typed")


def test_a_slider_edit_just_before_clicking_another_preset_asks(page, server) -> None:
    open_app(page, server)
    slider = field(page, "material.params.threshold").locator('input[type="range"]')
    slider.focus()
    page.keyboard.press("ArrowRight")
    value = doc_get(page, "material.params.threshold")
    assert value != 0.5
    page.locator('#preset-list li[data-name="cel-three-tone-torus"]').click(delay=0)
    page.locator("#dlg-confirm").wait_for(state="visible")
    page.locator("#dlg-confirm button[value=cancel]").click()
    assert doc_get(page, "material.params.threshold") == value
    # Saved to the browser too: a reload offers it.
    page.wait_for_function("(k) => localStorage.getItem(k) !== null", arg=KEY)
