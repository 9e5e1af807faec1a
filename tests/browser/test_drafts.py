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
