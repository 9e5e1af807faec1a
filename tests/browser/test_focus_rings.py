"""Keyboard users see where focus is: every Tab stop of the page, walked with
the Tab key, shows a focus ring whose pixels differ from the same pixels unfocused by a contrast
ratio of at least 3:1 (WCAG 2.2 non-text contrast, 1.4.11; the focus appearance rule 2.4.13
compares the same pixels focused and unfocused), around at least 90 % of its edge (a ring cut
off by a scrolling panel does not count), measured on screenshots."""

from __future__ import annotations

import numpy as np
import pytest

from .pageutil import open_app, screen_pixels, wait_settled

BAND_OUT = 5  # CSS px outside the element's edge that its ring may use
BAND_IN = 3  # and inside it (an inset ring)
MIN_RATIO = 3.0
MIN_COVER = 0.9

# The focused element, its box (a CodeMirror editor's focus is on its content, its ring is its
# host's, the pane it fills), and how to name it in a failure.
FOCUSED = """() => {
  const el = document.activeElement;
  if (!el || el === document.body) return null;
  const box = (el.closest('.cm-host') || el).getBoundingClientRect();
  const name = el.id ? '#' + el.id : el.tagName.toLowerCase()
    + (el.className && typeof el.className === 'string' ? '.' + el.className.split(' ')[0] : '');
  return { x: box.left, y: box.top, width: box.width, height: box.height,
           name: `${name} ${(el.getAttribute('aria-label') || el.textContent).trim().slice(0, 30)}`,
           editor: Boolean(el.closest('.cm-content')),
           seen: (window.__ringSeen ||= new Set()).has(el) };
}"""
# Remember the focused element (to come back to it after blur()) and that it was walked.
MARK = "() => { window.__ringEl = document.activeElement; window.__ringSeen.add(window.__ringEl); }"


def _luminance(rgb: np.ndarray) -> np.ndarray:
    c = rgb.astype(float) / 255
    c = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return c @ np.array([0.2126, 0.7152, 0.0722])


def ring_cover(page, box: dict) -> tuple[float, float]:  # noqa: ANN001
    """(fraction of the element's edge with a ring pixel of >= 3:1 against the unfocused
    pixel, the best ratio seen): from a screenshot focused and one after blur()."""
    vw, vh = page.viewport_size["width"], page.viewport_size["height"]
    x0 = max(0, int(box["x"]) - BAND_OUT - 1)
    y0 = max(0, int(box["y"]) - BAND_OUT - 1)
    x1 = min(vw, int(box["x"] + box["width"]) + BAND_OUT + 2)
    y1 = min(vh, int(box["y"] + box["height"]) + BAND_OUT + 2)
    clip = {"x": x0, "y": y0, "width": x1 - x0, "height": y1 - y0}
    focused = screen_pixels(page, clip, caret="hide")
    page.evaluate("() => document.activeElement.blur()")
    unfocused = screen_pixels(page, clip, caret="hide")
    la, lb = _luminance(focused), _luminance(unfocused)
    ratio = (np.maximum(la, lb) + 0.05) / (np.minimum(la, lb) + 0.05)
    ring = ratio >= MIN_RATIO
    # The element's edges in the clip's pixels; each edge position is covered when the band
    # across it (BAND_OUT outside to BAND_IN inside) holds a ring pixel.
    left, top = box["x"] - x0, box["y"] - y0
    right, bottom = left + box["width"], top + box["height"]
    h, w = ring.shape

    def span(a: float, b: float, n: int) -> slice:
        return slice(max(0, int(np.floor(a))), min(n, int(np.ceil(b))))

    xs = span(left, right, w)
    ys = span(top, bottom, h)
    sides = [
        ring[span(top - BAND_OUT, top + BAND_IN, h), xs].any(axis=0),
        ring[span(bottom - BAND_IN, bottom + BAND_OUT, h), xs].any(axis=0),
        ring[ys, span(left - BAND_OUT, left + BAND_IN, w)].any(axis=1),
        ring[ys, span(right - BAND_IN, right + BAND_OUT, w)].any(axis=1),
    ]
    covered = sum(int(s.sum()) for s in sides)
    total = sum(s.size for s in sides)
    return (covered / total if total else 0.0), float(ratio.max())


@pytest.mark.parametrize("sheet", [False, True], ids=["default", "sheet-open"])
def test_every_tab_stop_has_a_ring_of_3_to_1(page, server, sheet) -> None:  # noqa: ANN001
    open_app(page, server, "ink-sobel-part")
    wait_settled(page)
    if sheet:  # the contact sheet's panel and its viewer are stops too
        page.click("#btn-sheet")
        page.locator("#sheet-viewport").wait_for()
        page.mouse.click(2, 2)  # the walk starts at the top again, not after the Sheet button
    page.mouse.move(0, 0)
    page.keyboard.press("Tab")
    faint: list[str] = []
    stops = 0
    for _ in range(400):
        stop = page.evaluate(FOCUSED)
        if stop is None:  # past the last stop: the walk is done
            break
        if stop["seen"]:  # round to a stop already walked
            break
        stops += 1
        page.evaluate(MARK)
        editor = stop["editor"]
        cover, best = ring_cover(page, stop)
        if cover < MIN_COVER:
            faint.append(f"{stop['name']}: {cover:.0%} of its edge at 3:1 (best {best:.2f}:1)")
        page.evaluate("() => window.__ringEl.focus()")  # back, so that Tab goes on from it
        if editor:
            page.keyboard.press("Escape")  # Tab indents in the editor; Esc then Tab leaves
        page.keyboard.press("Tab")
    assert stops > 30, f"only {stops} Tab stops walked"
    assert faint == [], f"{len(faint)} of {stops} Tab stops without a visible ring:\n" + "\n".join(
        faint
    )
