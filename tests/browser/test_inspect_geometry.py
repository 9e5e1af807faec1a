"""What the inspector shows, as a person sees it: the loupe's
"1:1" is one screen pixel per image pixel (times the zoom) at device pixel ratios 1 and 2, checked
on a screenshot against the preview canvas's own pixels; and nothing the inspector shows (the
probe's readout, the compare status, pass times) moves the image."""

from __future__ import annotations

import numpy as np
import pytest

from .pageutil import WAIT_MS, canvas_pixels, open_app, screen_pixels, wait_settled

# The loupe canvas's content box (inside its border) in CSS pixels of the viewport.
LOUPE_BOX = """() => { const c = document.querySelector('.loupe');
  const r = c.getBoundingClientRect();
  return { x: r.left + c.clientLeft, y: r.top + c.clientTop, width: c.clientWidth,
           height: c.clientHeight }; }"""


@pytest.mark.parametrize("dpr", [1, 2])
def test_the_loupe_shows_one_screen_pixel_per_image_pixel(browser, server, dpr) -> None:  # noqa: ANN001
    context = browser.new_context(viewport={"width": 1280, "height": 800}, device_scale_factor=dpr)
    page = context.new_page()
    page.set_default_timeout(WAIT_MS)
    errors: list[str] = []
    page.on("console", lambda m: m.type == "error" and errors.append(m.text))
    try:
        open_app(page, server, "cel-two-tone-teapot")
        wait_settled(page)
        frame = canvas_pixels(page)  # the PNG the server sent, as the preview holds it
        assert page.evaluate("devicePixelRatio") == dpr
        for zoom in (1, 4):
            page.select_option("#loupe-zoom", str(zoom))
            box = page.evaluate(LOUPE_BOX)
            # Its content box lies on whole device pixels, so a screen pixel is a loupe pixel.
            for v in box.values():
                assert abs(v * dpr - round(v * dpr)) < 1e-6, box
            shot = screen_pixels(page, box)
            h, w = shot.shape[:2]
            assert (w, h) == (round(box["width"] * dpr), round(box["height"] * dpr))
            assert w % zoom == 0 and h % zoom == 0, (w, h, zoom)
            # The image pixel at the loupe's top-left corner; the loupe shows (w / zoom) of them.
            x0, y0 = page.evaluate("() => window.toonlab.inspect.loupe.pixelAt(0, 0)")
            n, m = w // zoom, h // zoom
            assert x0 >= 0 and y0 >= 0 and x0 + n <= frame.shape[1] and y0 + m <= frame.shape[0]
            expected = frame[y0 : y0 + m, x0 : x0 + n].repeat(zoom, axis=0).repeat(zoom, axis=1)
            diff = np.abs(shot.astype(int) - expected.astype(int)).max(axis=-1)
            bad = np.count_nonzero(diff > 2)
            assert bad == 0, (
                f"dpr {dpr}, zoom {zoom}: {bad} of {diff.size} screen pixels are not the image's"
                f" (largest difference {diff.max()})"
            )
            # The probe over the loupe names the pixel under the pointer.
            page.mouse.move(box["x"] + 10.5 / dpr * zoom, box["y"] + 20.5 / dpr * zoom)
            last = page.evaluate("() => window.toonlab.inspect.probe.last")
            assert (last["x"], last["y"]) == (x0 + 10, y0 + 20), (last, x0, y0)
            page.mouse.move(0, 0)
        assert errors == []
    finally:
        context.close()


STILL_IMAGE = """() => { const r = document.querySelector('#frame').getBoundingClientRect();
  return [r.left, r.top, r.width, r.height]; }"""


def test_nothing_the_inspector_shows_moves_the_image(page, server) -> None:  # noqa: ANN001
    open_app(page, server, "ink-sobel-part")
    wait_settled(page)
    where = page.evaluate(STILL_IMAGE)
    frame = page.locator("#frame").bounding_box()
    moved = []

    def check(what: str) -> None:
        now = page.evaluate(STILL_IMAGE)
        if now != where:
            moved.append(f"{what}: {where} -> {now}")

    # The probe's readout follows the pointer across the image (long and short texts) and is
    # cleared when it leaves.
    for fx, fy in [(0.5, 0.5), (0.02, 0.02), (0.98, 0.6), (0.3, 0.9), (0.5, 0.45)]:
        page.mouse.move(frame["x"] + frame["width"] * fx, frame["y"] + frame["height"] * fy)
        check(f"probe at {fx}, {fy}")
        assert page.text_content("#probe-readout"), (fx, fy)
    page.mouse.move(frame["x"] - 40, frame["y"] + 5)
    check("pointer left the image")
    # An exact probe (a click) answers a longer text.
    page.select_option("#target-select", "depth")
    wait_settled(page)
    check("target depth")
    page.mouse.click(frame["x"] + frame["width"] / 2, frame["y"] + frame["height"] / 2)
    page.wait_for_function("() => window.toonlab.inspect.probe.exact !== null")
    check("exact probe")
    page.select_option("#target-select", "final")
    wait_settled(page)
    # Compare on (wipe, the default mode) and difference: their long status lines.
    page.select_option("#compare-ref", "golden")
    page.wait_for_function("() => window.toonlab.inspect.compare.result !== null")
    check("compare with the golden (wipe)")
    page.click("#inspect-bar [data-mode=diff]")
    page.wait_for_function(
        "() => document.querySelector('#compare-status').textContent.includes('red: outside')"
    )
    check("difference")
    page.select_option("#compare-ref", "target:color")
    page.wait_for_function("() => window.toonlab.inspect.compare.refKey.startsWith('target:color')")
    check("compare with target color")
    page.select_option("#compare-ref", "")
    check("compare off")
    page.select_option("#loupe-zoom", "4")
    check("loupe on")
    assert moved == []
    assert page.console_errors == []
