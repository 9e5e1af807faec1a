"""The contact sheet view: the sheet at 1:1 (one screen pixel per sheet
pixel, checked on a screenshot against the sheet PNG the server made), zoomed and panned, and a
click on a cell opens that cell's values in the document (one undoable step)."""

from __future__ import annotations

import httpx
import numpy as np

from .pageutil import doc_get, open_app, png_pixels, screen_pixels, wait_new_frame, wait_settled

# The canvas's content box in CSS pixels, and the view: the sheet pixel at its top-left, the zoom.
VIEW = """() => { const v = window.toonlab.sheet.viewer; const c = v.canvas;
  const r = c.getBoundingClientRect();
  return { x: r.left, y: r.top, width: c.clientWidth, height: c.clientHeight,
           ox: v.ox, oy: v.oy, zoom: v.zoom, dpr: devicePixelRatio }; }"""


def _expect_sheet_on_screen(page, sheet: np.ndarray) -> None:  # noqa: ANN001
    """The screen shows the sheet from (ox, oy), each sheet pixel as zoom x zoom screen pixels
    (the parts of the view past the sheet's edge are the viewer's background)."""
    view = page.evaluate(VIEW)
    shot = screen_pixels(page, view)
    z = view["zoom"]
    assert z >= 1 and view["ox"] * z == int(view["ox"] * z), view
    h, w = shot.shape[:2]
    x0, y0 = view["ox"], view["oy"]
    # Which screen pixels show the sheet, and which sheet pixel each shows.
    sx = np.floor(x0 + np.arange(w) / z).astype(int)
    sy = np.floor(y0 + np.arange(h) / z).astype(int)
    inx = (sx >= 0) & (sx < sheet.shape[1])
    iny = (sy >= 0) & (sy < sheet.shape[0])
    assert inx.sum() > 100 and iny.sum() > 100, view
    expected = sheet[np.ix_(sy[iny], sx[inx])]
    seen = shot[np.ix_(iny, inx)]
    bad = np.count_nonzero(np.abs(seen.astype(int) - expected.astype(int)).max(axis=-1) > 2)
    assert bad == 0, f"{bad} of {seen.shape[0] * seen.shape[1]} screen pixels are not the sheet's"


def test_the_sheet_at_one_to_one_panned_zoomed_and_a_cell_opened(page, server) -> None:  # noqa: ANN001
    open_app(page, server, "cel-two-tone-teapot")
    wait_settled(page)
    page.click("#btn-sheet")
    page.fill('[aria-label="axis 1 path"]', "material.params.threshold")
    page.fill('[aria-label="axis 1 from"]', "0.2")
    page.fill('[aria-label="axis 1 to"]', "0.8")
    page.fill('[aria-label="axis 1 steps"]', "3")
    page.fill('[aria-label="axis 2 path"]', "material.params.highlight_threshold")
    page.fill('[aria-label="axis 2 from"]', "0.8")
    page.fill('[aria-label="axis 2 to"]', "0.9")
    page.fill('[aria-label="axis 2 steps"]', "2")
    page.click("#btn-sheet-render")
    page.wait_for_function("() => window.toonlab.sheet.record !== null", timeout=120_000)
    record = page.evaluate("() => window.toonlab.sheet.record")
    sheet = png_pixels(httpx.get(f"{server.url}{record['sheet']}").content)
    page.mouse.move(0, 0)  # no cell under the pointer (it would be outlined)
    # 1:1 from the top-left corner: the labels as the server drew them.
    assert page.evaluate(VIEW)["zoom"] == 1
    _expect_sheet_on_screen(page, sheet)
    # A drag pans by as many sheet pixels as the pointer moved screen pixels.
    view = page.evaluate(VIEW)
    page.mouse.move(view["x"] + 200, view["y"] + 150)
    page.mouse.down()
    page.mouse.move(view["x"] + 150, view["y"] + 120, steps=5)
    page.mouse.up()
    page.mouse.move(0, 0)
    after = page.evaluate(VIEW)
    assert (after["ox"], after["oy"]) == (view["ox"] + 50, view["oy"] + 30)
    _expect_sheet_on_screen(page, sheet)
    # The wheel zooms in (2x): each sheet pixel is 2 x 2 screen pixels.
    page.mouse.move(view["x"] + 100, view["y"] + 100)
    page.mouse.wheel(0, -100)
    page.wait_for_function("() => window.toonlab.sheet.viewer.zoom === 2")
    page.mouse.move(0, 0)
    _expect_sheet_on_screen(page, sheet)
    # A click on a cell (the first: threshold 0.2, highlight threshold 0.8) opens its values.
    page.select_option("#sheet-zoom", "1")
    cell = record["cells"][0]
    assert cell["values"] == {
        "material.params.threshold": 0.2,
        "material.params.highlight_threshold": 0.8,
    }
    v = page.evaluate(VIEW)
    x, y, w, h = cell["box"]
    cx = v["x"] + (x + w / 2 - v["ox"]) * v["zoom"] / v["dpr"]
    cy = v["y"] + (y + h / 2 - v["oy"]) * v["zoom"] / v["dpr"]
    assert v["x"] < cx < v["x"] + v["width"] and v["y"] < cy < v["y"] + v["height"], (v, cx, cy)
    seq = wait_settled(page)
    page.mouse.click(cx, cy)
    assert doc_get(page, "material.params.threshold") == 0.2
    assert doc_get(page, "material.params.highlight_threshold") == 0.8
    number = page.locator('.field[data-path="material.params.threshold"] input[type="number"]')
    page.wait_for_function("(el) => el.value === '0.2'", arg=number.element_handle())
    wait_new_frame(page, seq)
    assert "threshold 0.2" in page.text_content("#sheet-status")
    # From the keyboard: the arrow keys move the current cell (the first press picks the first
    # cell), Enter opens it: column 3, row 2 is threshold 0.8, highlight threshold 0.9.
    page.focus("#sheet-viewport")
    for key in ["ArrowRight", "ArrowRight", "ArrowRight", "ArrowDown", "Enter"]:
        page.keyboard.press(key)
    assert doc_get(page, "material.params.threshold") == 0.8
    assert doc_get(page, "material.params.highlight_threshold") == 0.9
    # Each opening is one step: two undos put both values back as the preset has them.
    page.locator("#btn-undo").click()
    assert doc_get(page, "material.params.threshold") == 0.2
    page.locator("#btn-undo").click()
    assert doc_get(page, "material.params.threshold") == 0.5
    assert doc_get(page, "material.params.highlight_threshold") == 0.95
    assert page.console_errors == []
