"""The GLSL editor: compile errors on the right line with the last image kept, live frames back
after the fix, user uniforms from annotations, animation from u_time, hot reload."""

from __future__ import annotations

from .pageutil import (
    WAIT_MS,
    canvas_pixels,
    differs,
    doc_get,
    drag_slider,
    editor_line_of,
    field,
    frame_seq,
    lint_marker_lines,
    open_app,
    wait_new_frame,
    wait_settled,
)

FRAG = "cel/cel.frag"


def _put_cursor(page, path: str, line: int, at_end_minus: int = 0) -> None:  # noqa: ANN001
    """Click the tab, then place the cursor on a line (at its end, less some characters)."""
    page.locator(f'#tabs .tab[data-path="{path}"]').click()
    page.evaluate(
        """([path, line, back]) => {
          const view = window.toonlab.editor.tabs.get(path).view;
          const l = view.state.doc.line(line);
          view.dispatch({ selection: { anchor: l.to - back }, scrollIntoView: true });
          view.focus();
        }""",
        [path, line, at_end_minus],
    )


def _edit(page, path: str, find: str, replace: str) -> None:  # noqa: ANN001
    """Replace text through the editor (as a paste would): goes through its change listener."""
    page.evaluate(
        """([path, find, replace]) => {
          const view = window.toonlab.editor.tabs.get(path).view;
          const text = view.state.doc.toString();
          const at = text.indexOf(find);
          if (at < 0) throw new Error('not found: ' + find);
          view.dispatch({ changes: { from: at, to: at + find.length, insert: replace } });
        }""",
        [path, find, replace],
    )


def test_syntax_error_marks_the_line_keeps_the_image_and_the_fix_restores_frames(
    page, server
) -> None:
    open_app(page, server)
    assert page.locator(f'#tabs .tab[data-path="{FRAG}"]').get_attribute("aria-selected") == "true"
    good = canvas_pixels(page)
    line = editor_line_of(page, FRAG, "float t = key_ndotl();")
    _put_cursor(page, FRAG, line, at_end_minus=1)  # just before the ';'
    page.keyboard.type("+")  # 'float t = key_ndotl()+;' is a syntax error on this line
    page.wait_for_function("() => document.querySelector('#preview').dataset.state === 'stale'")
    page.wait_for_function(
        '(p) => document.querySelector(`.cm-host[data-path="${p}"] .cm-lint-marker-error`)',
        arg=FRAG,
    )
    assert lint_marker_lines(page, FRAG) == [line]
    assert page.locator(f'#tabs .tab[data-path="{FRAG}"] .badge.error').is_visible()
    status = page.locator("#preview-status")
    assert status.is_visible() and f"{FRAG}:{line}" in status.text_content()
    assert not differs(good, canvas_pixels(page), min_fraction=0.0)  # the last good image stays
    assert FRAG in doc_get(page, "shaders")

    seq = frame_seq(page)
    page.keyboard.press("Backspace")  # the fix
    wait_new_frame(page, seq)
    wait_settled(page)
    assert page.locator("#preview").get_attribute("data-state") == "live"
    assert lint_marker_lines(page, FRAG) == []
    assert not page.locator("#preview-status").is_visible()
    assert not differs(good, canvas_pixels(page), min_fraction=0.0005)
    # Back to the file on disk: the override is dropped again.
    assert FRAG not in (doc_get(page, "shaders") or {})


def test_annotated_user_uniform_gets_a_control(page, server) -> None:
    open_app(page, server)
    before = canvas_pixels(page)
    seq = frame_seq(page)
    _edit(
        page,
        FRAG,
        "out vec4 frag_color;",
        "out vec4 frag_color;\nuniform float u_wobble; // @range 0 1 0.25 how dark",
    )
    _edit(page, FRAG, "frag_color = vec4(color", "frag_color = vec4(color * u_wobble")
    row = field(page, "uniforms.u_wobble")
    row.wait_for()
    slider = row.locator('input[type="range"]')
    assert (slider.get_attribute("min"), slider.get_attribute("max")) == ("0", "1")
    page.wait_for_function("() => window.toonlab.doc.preset.uniforms?.u_wobble === 0.25")
    wait_new_frame(page, seq)
    dark = canvas_pixels(page)
    assert differs(before, dark)
    seq = wait_settled(page)
    drag_slider(page, "uniforms.u_wobble", 1.0)
    wait_new_frame(page, seq)
    wait_settled(page)
    assert doc_get(page, "uniforms.u_wobble") > 0.9
    assert differs(dark, canvas_pixels(page))


def test_time_in_the_shader_animates_with_play_pause_and_scrub(page, server) -> None:
    open_app(page, server)
    assert not page.locator("#timeline").is_visible()
    _edit(
        page,
        FRAG,
        "frag_color = vec4(color",
        "color *= 0.55 + 0.45 * sin(u_time * 3.0);\n    frag_color = vec4(color",
    )
    page.locator("#timeline").wait_for(state="visible")
    seq = wait_settled(page)
    first = canvas_pixels(page)
    page.locator("#btn-play").click()
    seq = wait_new_frame(page, seq)
    seq = wait_new_frame(page, seq)
    wait_new_frame(page, seq)
    page.locator("#btn-play").click()  # pause
    t = page.evaluate("window.toonlab.timeline.time")
    assert t > 0
    seq = wait_settled(page)
    assert differs(first, canvas_pixels(page))
    page.locator("#time-scrub").fill("0")
    wait_new_frame(page, seq)
    wait_settled(page)
    assert page.evaluate("window.toonlab.timeline.time") == 0
    assert not differs(first, canvas_pixels(page), min_fraction=0.0005)


def test_a_shader_changed_on_disk_reloads_in_its_tab(page, server) -> None:
    open_app(page, server)
    path = server.shaders_dir / "cel" / "cel.frag"
    original = path.read_text()
    try:
        path.write_text(original.replace("// Cel shading:", "// Hot reloaded. Cel shading:", 1))
        page.wait_for_function(
            "(p) => window.toonlab.editor.getText(p).includes('Hot reloaded.')",
            arg=FRAG,
            timeout=WAIT_MS,
        )
        assert not page.locator("#doc-dirty").is_visible()
    finally:
        path.write_text(original)
