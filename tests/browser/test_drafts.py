"""Draft frames while dragging: without multisampling while the mouse is down, the full frame
when it is let go, and none at all with the stage's draft box unticked."""

from __future__ import annotations

from pathlib import Path

import httpx

from .pageutil import (
    canvas_pixels,
    differs,
    frame_seq,
    open_app,
    png_pixels,
    press_slider,
    wait_settled,
)

SLIDER = "material.params.threshold"


def _wait_frame_after(page, seq: int) -> dict:  # noqa: ANN001
    page.wait_for_function(
        "(s) => Number(document.querySelector('#preview').dataset.seq) > s", arg=seq
    )
    return page.evaluate("window.toonlab.preview.lastMeta")


def test_dragging_a_slider_shows_drafts_then_the_full_frame_on_release(page, server) -> None:
    open_app(page, server)
    assert page.locator("#draft-toggle").is_checked()  # on by default
    assert page.evaluate("window.toonlab.doc.preset.samples") > 1  # else drafts change nothing
    seq = frame_seq(page)
    press_slider(page, SLIDER, 0.8)
    meta = _wait_frame_after(page, seq)  # a frame painted while the mouse is still down
    assert meta["draft"] is True
    assert page.get_attribute("#preview", "data-draft") == "true"
    assert "draft" in page.locator("#stat-server").text_content()
    draft = canvas_pixels(page)
    page.mouse.up()
    page.wait_for_function("() => document.querySelector('#preview').dataset.draft === 'false'")
    wait_settled(page)
    assert page.evaluate("window.toonlab.preview.lastMeta.draft") is False
    full = canvas_pixels(page)
    assert differs(draft, full, min_fraction=0.0005)  # the anti-aliased edges came back
    preset = page.evaluate("window.toonlab.doc.preset")
    reference = httpx.post(f"{server.url}/api/render", json=preset, timeout=60).content
    assert not differs(png_pixels(reference), full, min_fraction=0.0)


def test_with_the_draft_box_off_every_frame_is_full_quality(page, server) -> None:
    open_app(page, server)
    page.locator("#draft-toggle").uncheck()
    seq = frame_seq(page)
    press_slider(page, SLIDER, 0.2)
    meta = _wait_frame_after(page, seq)
    assert meta["draft"] is False
    page.mouse.up()
    wait_settled(page)
    # Remembered in this browser: a reload keeps it off.
    page.reload()
    open_app(page, server)
    assert not page.locator("#draft-toggle").is_checked()


def test_png_export_of_a_draft_on_screen_downloads_the_full_frame(page, server) -> None:
    open_app(page, server)
    seq = frame_seq(page)
    press_slider(page, SLIDER, 0.7)
    assert _wait_frame_after(page, seq)["draft"] is True
    page.locator("#btn-export-png").focus()
    with page.expect_download() as info:
        page.keyboard.press("Enter")  # the mouse is still held on the slider
    data = Path(info.value.path()).read_bytes()
    page.mouse.up()
    preset = page.evaluate("window.toonlab.doc.preset")
    full = httpx.post(f"{server.url}/api/render", json=preset, timeout=60).content
    assert not differs(png_pixels(data), png_pixels(full), min_fraction=0.0)


# Every DOM mutation while the observer runs: [type, where (the nearest element with an id), the
# attribute, the node's tag, whether an attribute was set to the value it had].
WATCH_MUTATIONS = """() => { window.__mutations = [];
  window.__observer = new MutationObserver((records) => { for (const r of records) {
    const el = r.target.nodeType === Node.TEXT_NODE ? r.target.parentElement : r.target;
    const owner = el.closest('[id]');
    const same = r.type === 'attributes' && r.oldValue === el.getAttribute(r.attributeName);
    window.__mutations.push([r.type, owner ? owner.id : '', r.attributeName || '', el.tagName,
                             same]);
  } });
  window.__observer.observe(document, { subtree: true, childList: true, attributes: true,
                                        attributeOldValue: true, characterData: true }); }"""


def test_a_drag_frame_rebuilds_nothing_it_does_not_change(page, server) -> None:  # noqa: ANN001
    # Per painted frame and per slider step the page must not rebuild the pass times, re-create
    # the header's figures and the field rules' messages, or set every bounded input's min and
    # max again: that would relayout and repaint the panel and the bars on every frame.
    # A drag frame changes text (figures, the sibling limit's message), the preview's data-seq,
    # the undo button's title, the sibling limit (highlight threshold's minimum follows the
    # threshold); no element is added or removed, and nothing is set to the value it had.
    open_app(page, server, "cel-three-tone-torus")
    wait_settled(page)
    press_slider(page, SLIDER, 0.35)  # the first step makes the undo step and the dirty dot
    page.wait_for_timeout(300)
    page.evaluate(WATCH_MUTATIONS)
    slider = page.locator(f'.field[data-path="{SLIDER}"] input[type="range"]').bounding_box()
    y = slider["y"] + slider["height"] / 2
    before = int(page.get_attribute("#preview", "data-seq"))
    for i in range(40):  # a slow back and forth, never back at the saved value
        x = slider["x"] + slider["width"] * (0.3 + 0.2 * abs((i % 20) - 10) / 10)
        page.mouse.move(x, y)
        page.wait_for_timeout(20)
    page.wait_for_function(
        "(s) => Number(document.querySelector('#preview').dataset.seq) > s + 3", arg=before
    )
    mutations = page.evaluate(
        "() => { window.__observer.disconnect(); return window.__mutations; }"
    )
    page.mouse.up()
    rebuilt = sorted({(m[1], m[3]) for m in mutations if m[0] == "childList"})
    assert rebuilt == [], f"elements added or removed during a drag, in: {rebuilt}"
    again = sorted({(m[1], m[2], m[3]) for m in mutations if m[0] == "attributes" and m[4]})
    assert again == [], f"attributes set to the value they had, during a drag: {again}"
    assert any(m[0] == "characterData" for m in mutations)  # the figures did change
