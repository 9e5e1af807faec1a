"""`toonlab regress --report DIR`'s index.html in Chromium: failures first,
each preset's baseline, actual and the comparison's map, the renderer of each, a working wipe
and flicker."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from server.devserver import CHROMIUM
from server.preset_store import PresetStore
from server.regress import Regression
from server.regress_report import write_html_report
from server.render.png import encode_png

from ..conftest import PRESETS

GOLDEN_BY = "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 22.3.6"
NOW = "softpipe | 3.3 (Core Profile) Mesa 22.3.6"


def bar(value: int) -> bytes:
    img = np.full((64, 64, 3), 90, np.uint8)
    img[:, 20:44] = value
    return encode_png(img)


def make_report(tmp: Path) -> Path:
    store = PresetStore(PRESETS)
    golden, report = tmp / "golden", tmp / "report"
    maker = Regression(golden, report, GOLDEN_BY)
    names = ["cel-two-tone-teapot", "tf2-teapot", "gooch-teapot"]
    for name in names:
        maker.check(store.load(name), lambda _p: bar(200), update=True)
    now = Regression(golden, report, NOW)
    outcomes = [
        now.check(store.load("cel-two-tone-teapot"), lambda _p: bar(200)),
        now.check(store.load("tf2-teapot"), lambda _p: bar(120)),  # a colour changed
        now.check(store.load("gooch-teapot"), lambda _p: bar(201)),
    ]
    for o in outcomes:
        o.renderer = NOW
    assert [o.status for o in outcomes] == ["passed", "failed", "passed"]
    return write_html_report(outcomes, NOW, report)


def test_the_report_puts_failures_first_and_its_views_work(browser, tmp_path):
    if not Path(CHROMIUM).exists():
        pytest.skip(f"no Chromium at {CHROMIUM}")
    index = make_report(tmp_path)
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("console", lambda m: m.type == "error" and errors.append(m.text))
    page.goto(index.as_uri())
    order = page.eval_on_selector_all(
        "section.case", "els => els.map(e => [e.id, e.dataset.status])"
    )
    assert order == [
        ["tf2-teapot", "failed"], ["cel-two-tone-teapot", "passed"], ["gooch-teapot", "passed"]
    ]  # fmt: skip
    assert "1 failed, 2 passed" in page.inner_text("#summary")
    assert NOW in page.inner_text("#summary")
    failed = page.locator("#tf2-teapot")
    text = failed.inner_text()
    assert "of pixels differ beyond a pixel's shift" in text and "local mean moved" in text
    assert "largest_cluster\tnot counted" in text
    captions = failed.locator("figcaption").all_inner_texts()
    assert GOLDEN_BY in captions[0] and NOW in captions[1] and "map" in captions[2]
    # Every image there and decoded: baseline, actual, map, and the wipe's and flicker's.
    sizes = page.eval_on_selector_all("img", "els => els.map(e => [e.complete, e.naturalWidth])")
    assert len(sizes) == 3 * 7 and all(s == [True, 64] for s in sizes)
    # The wipe moves with its slider; the flicker switches on a click and on the keyboard.
    wipe = failed.locator("input[type=range]")
    wipe.fill("20")
    assert failed.locator(".wipe").evaluate("e => e.style.getPropertyValue('--wipe')") == "20%"
    flicker = failed.locator(".flicker")
    actual = flicker.locator("img").nth(1)
    assert failed.locator(".showing").inner_text() == "actual"
    flicker.click()
    assert failed.locator(".showing").inner_text() == "golden"
    assert actual.evaluate("e => getComputedStyle(e).visibility") == "hidden"
    flicker.focus()
    page.keyboard.press("Space")
    assert failed.locator(".showing").inner_text() == "actual"
    assert actual.evaluate("e => getComputedStyle(e).visibility") == "visible"
    assert not errors, errors
    context.close()
