"""Small rough edges of the page, each as the user meets it."""

from __future__ import annotations

import shutil

from .pageutil import doc_get, open_app, wait_settled


def test_revert_file_takes_the_annotated_uniforms_value_with_it(page, server) -> None:  # noqa: ANN001
    open_app(page, server, "cel-two-tone-teapot")
    path = "cel/cel.frag"
    page.locator(f'#tabs .tab[data-path="{path}"]').click()
    # As a paste would: through the editor's change listener.
    page.evaluate(
        """(path) => {
          const view = window.toonlab.editor.tabs.get(path).view;
          const text = view.state.doc.toString();  // at the start of the output's line
          const at = text.lastIndexOf('\\n', text.indexOf('out vec4 frag_color;')) + 1;
          const line = 'uniform float u_wobble; // @range 0 1 0.5\\n';
          view.dispatch({ changes: { from: at, insert: line } });
        }""",
        path,
    )
    page.wait_for_function("() => (window.toonlab.doc.preset.uniforms || {}).u_wobble === 0.5")
    assert page.locator("#doc-dirty").is_visible()
    page.locator("#btn-revert-file").click()
    page.wait_for_function("() => !window.toonlab.doc.dirty")
    assert "u_wobble" not in (doc_get(page, "uniforms") or {})
    assert not page.locator("#doc-dirty").is_visible()


def test_delete_opens_the_neighbour_not_the_first_preset(page, server) -> None:  # noqa: ANN001
    victim = "xtoon-aerial-torus-doomed"
    shutil.copy(
        server.presets_dir / "xtoon-aerial-torus.json", server.presets_dir / f"{victim}.json"
    )
    text = (server.presets_dir / f"{victim}.json").read_text()
    (server.presets_dir / f"{victim}.json").write_text(
        text.replace('"xtoon-aerial-torus"', f'"{victim}"')
    )
    open_app(page, server, victim)
    order = page.evaluate(
        "() => [...document.querySelectorAll('#preset-list [role=option]')]"
        ".map((li) => li.dataset.name)"
    )
    expected = order[order.index(victim) + 1]
    page.locator("#btn-delete").click()
    page.locator("#dlg-confirm-ok").click()
    page.wait_for_function("(n) => window.toonlab.doc.name === n", arg=expected)
    assert expected.startswith("xtoon-")  # its neighbour in the list, not cel-… (the first)


def test_header_says_stale_while_the_preview_is(page, server) -> None:  # noqa: ANN001
    open_app(page, server, "cel-two-tone-teapot")
    assert page.locator("#conn").get_attribute("data-state") == "live"
    # An invalid size is refused by the server: the last good frame stays up, stale.
    page.evaluate("() => window.toonlab.doc.set(['size'], [5, 5])")
    page.wait_for_function("() => document.querySelector('#preview').dataset.state === 'stale'")
    assert page.locator("#conn").get_attribute("data-state") == "stale"
    assert page.locator("#conn").inner_text() == "stale"
    page.evaluate("() => window.toonlab.doc.set(['size'], [256, 256])")
    wait_settled(page)
    assert page.locator("#conn").get_attribute("data-state") == "live"
    assert page.locator("#conn").inner_text() == "live"


def test_help_says_how_to_leave_the_editor(page, server) -> None:  # noqa: ANN001
    open_app(page, server)
    page.locator("#btn-help").click()
    row = page.locator("#help-tab-key")
    assert row.is_visible()
    assert "Esc" in row.inner_text() and "Tab" in row.inner_text()
    # And the editor's own text area says so to a screen reader.
    content = page.locator(".cm-host:not([hidden]) .cm-content")
    assert "Esc then Tab" in content.get_attribute("aria-description")


def test_preset_list_is_grouped_collapsible_and_filtered(page, server) -> None:  # noqa: ANN001
    open_app(page, server, "cel-two-tone-teapot")
    groups = page.evaluate(
        "() => [...document.querySelectorAll('#preset-list .pgroup')].map((g) => g.dataset.group)"
    )
    assert groups[:2] == ["cel", "gooch"] and groups[-2:] == ["edges", "post"]
    head = page.locator('.pgroup[data-group="gooch"] > .pgroup-head')
    assert head.get_attribute("aria-expanded") == "true"
    head.click()
    assert (
        page.locator('.pgroup[data-group="gooch"] > .pgroup-head').get_attribute("aria-expanded")
        == "false"
    )
    assert not page.locator('#preset-list li[data-name="gooch-teapot"]').is_visible()
    # Remembered across a reload.
    page.reload()
    open_app(page, server, "cel-two-tone-teapot")
    assert not page.locator('#preset-list li[data-name="gooch-teapot"]').is_visible()
    # The filter keeps working, and opens the groups that hold a match.
    page.locator("#preset-filter").fill("gooch-tea")
    shown = page.evaluate(
        "() => [...document.querySelectorAll('#preset-list [role=option]')]"
        ".filter((li) => li.offsetParent).map((li) => li.dataset.name)"
    )
    assert shown == ["gooch-teapot"]
    page.locator("#preset-filter").fill("")
    assert page.locator('#preset-list li[data-name="xtoon-aerial-torus"]').is_visible()
