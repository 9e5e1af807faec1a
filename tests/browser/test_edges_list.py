"""The preset's pass lists on the page: edge entries added with their technique's defaults, their
params streamed live from schema-made controls, moved by keyboard, removed; the pass inspector
follows the list by the server's own target rule; the post list says it has no techniques yet;
every preset the server lists is in the browser."""

from __future__ import annotations

import json
import re

import httpx

from server.preset import Preset
from server.targets import available_targets

from .pageutil import (
    canvas_pixels,
    differs,
    doc_get,
    drag_slider,
    field,
    open_app,
    target_options,
    wait_new_frame,
    wait_settled,
)

PRESET = "gooch-part-red"  # hard edges: explicit edges draw creases as well as silhouettes
EDGES = '.tech-list[data-path="edges"]'


def techniques(server) -> dict[str, dict]:  # noqa: ANN001
    listing = httpx.get(f"{server.url}/api/techniques", timeout=30).json()
    return {t["name"]: t for t in listing["techniques"]}


def add_edge(page, name: str) -> None:  # noqa: ANN001
    count = page.locator(f"{EDGES} .tech-entry").count()
    page.locator(f"{EDGES} select.tech-pick").select_option(name)
    page.locator(f"{EDGES} button.tech-add").click()
    page.locator(f"{EDGES} .tech-entry").nth(count).wait_for()


def wait_doc(page, condition: str) -> None:  # noqa: ANN001
    """Wait until a JS condition on `d`, the open preset, holds."""
    page.wait_for_function(f"() => {{ const d = window.toonlab.doc.preset; return {condition}; }}")


def test_add_change_and_remove_an_explicit_edges_entry(page, server) -> None:
    seq = open_app(page, server, PRESET)
    assert doc_get(page, "edges") == []
    assert "edge_lines" not in target_options(page)
    plain = canvas_pixels(page)

    add_edge(page, "explicit_edges")
    seq = wait_new_frame(page, seq)
    wait_settled(page)
    # The technique's defaults fill the params, so the saved preset says what it renders.
    assert doc_get(page, "edges") == [
        {"technique": "explicit_edges", "params": techniques(server)["explicit_edges"]["defaults"]}
    ]
    inked = canvas_pixels(page)
    assert differs(plain, inked)
    # Dark ink on a light part: the new pixels are darker.
    changed = (abs(plain.astype(int) - inked.astype(int)) > 8).any(axis=-1)
    assert inked[changed].mean() < plain[changed].mean()
    assert page.locator("#doc-dirty").is_visible()
    # The entry's controls come from its schema, like the material's.
    for key in ("crease_angle", "silhouette_width", "silhouette_color", "show_classes"):
        assert field(page, f"edges.0.params.{key}").count() == 1, key
    assert "edge_lines" in target_options(page)

    # A slider in the entry streams like a material slider.
    drag_slider(page, "edges.0.params.silhouette_width", 0.5)
    seq = wait_new_frame(page, seq)
    wait_settled(page)
    width = doc_get(page, "edges.0.params.silhouette_width")
    assert 12 < width < 20
    wide = canvas_pixels(page)
    assert differs(inked, wide)
    assert (wide.sum(axis=-1) < 100).sum() > (inked.sum(axis=-1) < 100).sum()  # more ink

    # The pass inspector shows the new target.
    page.locator("#target-select").select_option("edge_lines")
    seq = wait_new_frame(page, seq)
    wait_settled(page)
    assert page.evaluate("window.toonlab.preview.lastMeta.target") == "edge_lines"

    page.get_by_role("button", name=re.compile(r"^Remove: edge pass 1")).click()
    seq = wait_new_frame(page, seq)
    wait_settled(page)
    assert doc_get(page, "edges") == []
    assert page.locator(f"{EDGES} .tech-entry").count() == 0
    assert "edge_lines" not in target_options(page)
    assert page.locator("#target-select").input_value() == "final"
    assert not differs(plain, canvas_pixels(page), min_fraction=0.0005)
    assert not page.locator("#doc-dirty").is_visible()  # back to the saved preset
    assert page.console_errors == []


def test_reorder_by_keyboard_is_saved_and_exported_and_targets_follow(page, server) -> None:
    open_app(page, server, PRESET)
    add_edge(page, "sobel")
    add_edge(page, "explicit_edges")
    add_edge(page, "sobel")
    # Tell the two Sobels apart, through the entry's own number field.
    field(page, "edges.0.params.normal_threshold").locator('input[type="number"]').fill("1.5")
    wait_doc(page, "d.edges[0].params.normal_threshold === 1.5")
    order = lambda: [  # noqa: E731
        (e["technique"], e["params"].get("normal_threshold")) for e in doc_get(page, "edges")
    ]
    assert order() == [("sobel", 1.5), ("explicit_edges", None), ("sobel", 0.8)]

    # The page lists the targets the server would accept, suffixes and all.
    preset = Preset.model_validate(page.evaluate("window.toonlab.doc.preset"))
    assert target_options(page) == available_targets(preset)
    assert "sobel-2" in target_options(page) and "edge_lines" in target_options(page)

    # Keyboard: the move buttons are named for screen readers and keep the focus on the entry.
    page.get_by_role("button", name=re.compile(r"^Move down: edge pass 1, .*Sobel")).focus()
    page.keyboard.press("Enter")
    wait_doc(page, "d.edges[1].params.normal_threshold === 1.5")
    assert order() == [("explicit_edges", None), ("sobel", 1.5), ("sobel", 0.8)]
    focused = page.evaluate("document.activeElement.getAttribute('aria-label')")
    assert re.match(r"Move down: edge pass 2, .*Sobel", focused), focused
    page.keyboard.press("Space")  # the same button, now on entry 2: down to the end
    wait_doc(page, "d.edges[2].params.normal_threshold === 1.5")
    # At the end "down" is disabled, so the focus is on the same entry's "up".
    focused = page.evaluate("document.activeElement.getAttribute('aria-label')")
    assert re.match(r"Move up: edge pass 3, .*Sobel", focused), focused
    assert (
        page.locator("#sr-status").text_content() == "Moved Silhouette: image processing"
        " (Sobel on normal and depth) to position 3 of 3"
    )
    assert order() == [("explicit_edges", None), ("sobel", 0.8), ("sobel", 1.5)]
    # The targets follow the list: the Sobel now second keeps the plain names.
    preset = Preset.model_validate(page.evaluate("window.toonlab.doc.preset"))
    assert target_options(page) == available_targets(preset)
    wait_settled(page)

    # Saved: the file has the new order.
    page.locator("#btn-save-as").click()
    page.locator("#dlg-name-input").fill("edges-order")
    page.locator("#dlg-name-ok").click()
    page.wait_for_function("() => window.toonlab.doc.name === 'edges-order'")
    page.locator("#doc-dirty").wait_for(state="hidden")
    path = server.presets_dir / "edges-order.json"
    try:
        saved = json.loads(path.read_text())
        assert [e["technique"] for e in saved["edges"]] == ["explicit_edges", "sobel", "sobel"]
        assert saved["edges"][1]["params"]["normal_threshold"] == 0.8
        assert saved["edges"][2]["params"]["normal_threshold"] == 1.5

        # Exported: the curl command carries the same list.
        page.locator("#btn-copy-curl").click()
        page.wait_for_function(
            "() => [...document.querySelectorAll('.toast')]"
            ".some((t) => t.textContent.includes('copied'))"
        )
        command = page.evaluate("navigator.clipboard.readText()")
        body = json.loads(command.split("\n")[2])
        assert body["edges"] == saved["edges"]

        # A reload shows the saved list, in order, each entry's controls from its schema.
        page.reload()
        open_app(page, server, "edges-order")
        names = page.locator(f"{EDGES} .tech-entry").evaluate_all(
            "els => els.map((e) => e.dataset.technique)"
        )
        assert names == ["explicit_edges", "sobel", "sobel"]
        box = field(page, "edges.2.params.normal_threshold").locator('input[type="number"]')
        assert box.input_value() == "1.5"
    finally:
        path.unlink(missing_ok=True)


def test_post_list_says_no_techniques_exist_yet(page, server) -> None:
    open_app(page, server)
    if any(t["kind"] == "post" for t in techniques(server).values()):
        return  # post techniques exist: the edges tests cover the same component
    page.locator('[data-section="post"] > summary').click()
    post = page.locator('.tech-list[data-path="post"]')
    assert post.locator("select.tech-pick").is_disabled()
    assert "no post techniques exist yet" in post.locator("select.tech-pick").text_content()
    assert post.locator("button.tech-add").is_disabled()


def test_every_listed_preset_is_in_the_browser(page, server) -> None:
    # An inked preset written to the folder shows up like any other.
    path = server.presets_dir / "ink-browser-test.json"
    data = json.loads((server.presets_dir / f"{PRESET}.json").read_text())
    data.update(name="ink-browser-test", edges=[{"technique": "explicit_edges", "params": {}}])
    path.write_text(json.dumps(data))
    try:
        open_app(page, server)
        page.locator('#preset-list li[data-name="ink-browser-test"]').wait_for()
        listed = httpx.get(f"{server.url}/api/presets", timeout=30).json()["presets"]
        shown = page.locator("#preset-list li").evaluate_all("ls => ls.map((e) => e.dataset.name)")
        assert sorted(shown) == sorted(p["name"] for p in listed)
    finally:
        path.unlink()


def test_the_inspector_lists_only_the_targets_a_mode_makes(page, server) -> None:
    """A single-pass blur has no horizontal pass: the menu drops `blur.horizontal` as the
    server does (the technique's target_when), and offers it again for the separable form."""
    open_app(page, server, PRESET)
    post = '.tech-list[data-path="post"]'
    page.locator(post).evaluate("(el) => { const d = el.closest('details'); if (d) d.open = 1; }")
    page.locator(f"{post} select.tech-pick").select_option("blur")
    page.locator(f"{post} button.tech-add").click()
    page.locator(f"{post} .tech-entry").first.wait_for()
    page.wait_for_function(
        "() => [...document.querySelectorAll('#target-select option')]"
        ".some((o) => o.value === 'blur.horizontal')"
    )
    field(page, "post.0.params.form").locator("select").select_option('"single_pass"')
    wait_doc(page, "d.post[0].params.form === 'single_pass'")
    page.wait_for_function(
        "() => ![...document.querySelectorAll('#target-select option')]"
        ".some((o) => o.value === 'blur.horizontal')"
    )
    preset = Preset.model_validate(page.evaluate("window.toonlab.doc.preset"))
    assert target_options(page) == available_targets(preset)
