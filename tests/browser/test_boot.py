"""The page is ready when it looks ready, over repeated fresh loads at 1280×800:

- a control focused as soon as the preview is live keeps the focus (the panel is built once per
  document change, and a rebuild that must happen keeps the focused field and its caret);
- until boot is done the page says it is busy (aria-busy, inert regions, disabled actions, a
  visible "loading" line), every top-bar action works the moment it is enabled, and a failed
  boot fetch names what failed and offers a retry;
- the preview's toolbars do not wrap at 1280 px and leave no empty band above the image."""

from __future__ import annotations

import pytest

from .pageutil import WAIT_MS, doc_get, field, open_app

LOADS = 5
LIVE = "() => document.querySelector('#preview')?.dataset.state === 'live'"


@pytest.fixture
def fresh(browser, server):  # noqa: ANN001, ANN201
    """Opens a fresh context and page (no cache, no storage) at 1280×800 per call."""
    contexts = []

    def open_page():  # noqa: ANN202
        context = browser.new_context(viewport={"width": 1280, "height": 800})
        contexts.append(context)
        page = context.new_page()
        page.set_default_timeout(WAIT_MS)
        page.console_errors = []  # type: ignore[attr-defined]
        page.on("pageerror", lambda e: page.console_errors.append(f"pageerror: {e}"))  # type: ignore[attr-defined]
        return page

    yield open_page
    for context in contexts:
        context.close()


def test_a_control_focused_as_soon_as_the_preview_is_live_keeps_the_focus(fresh, server) -> None:  # noqa: ANN001
    lost = []
    for load in range(LOADS):
        page = fresh()
        page.goto(f"{server.url}/#cel-two-tone-teapot")
        page.wait_for_function(LIVE)
        slider = field(page, "material.params.threshold").locator('input[type="range"]')
        slider.focus()
        page.wait_for_timeout(1500)
        where = page.evaluate(
            "() => { const a = document.activeElement;"
            " return `${a.tagName} ${a.type ?? ''} ${a.closest('.field')?.dataset.path ?? ''}`; }"
        )
        before = doc_get(page, "material.params.threshold")
        page.keyboard.press("ArrowRight")
        page.wait_for_timeout(100)
        after = doc_get(page, "material.params.threshold")
        if where != "INPUT range material.params.threshold" or not after > before:
            lost.append(f"load {load}: focus on {where!r}, threshold {before} -> {after}")
        assert page.console_errors == []
    assert lost == []


def test_a_rebuild_keeps_the_focused_field_and_its_caret(fresh, server) -> None:  # noqa: ANN001
    page = fresh()
    open_app(page, server, "cel-two-tone-teapot")
    box = field(page, "material.params.lit_color").locator('input[type="text"]')
    box.focus()
    page.evaluate("() => document.activeElement.setSelectionRange(2, 4)")
    page.evaluate("() => window.toonlab.controls.rebuild()")
    state = page.evaluate(
        "() => { const a = document.activeElement; return [a.closest('.field')?.dataset.path,"
        " a.type, a.selectionStart, a.selectionEnd, a.isConnected]; }"
    )
    assert state == ["material.params.lit_color", "text", 2, 4, True]


# Each top-bar action and what its click must open.
ACTIONS = {
    "#btn-save-as": "() => document.querySelector('#dlg-name').open",
    "#btn-delete": "() => document.querySelector('#dlg-confirm').open",
    "#btn-help": "() => document.querySelector('#dlg-help').open",
    "#btn-history": "() => !document.querySelector('#history-panel').hidden",
}
CLOSE = (
    "() => { for (const d of document.querySelectorAll('dialog[open]')) d.close('cancel');"
    " const p = document.querySelector('#history-panel'); if (p && !p.hidden)"
    " document.querySelector('#btn-history').click(); }"
)


def test_each_top_bar_action_works_the_moment_it_is_enabled(fresh, server) -> None:  # noqa: ANN001
    names = list(ACTIONS)
    dead = []
    for load in range(LOADS):
        page = fresh()
        page.goto(f"{server.url}/#cel-two-tone-teapot")
        # A different action first on each load: the first click comes as early as it can.
        order = names[load % len(names) :] + names[: load % len(names)]
        for selector in order:
            page.locator(selector).click()  # waits until it is visible and enabled
            try:
                page.wait_for_function(ACTIONS[selector], timeout=10_000)
            except Exception:  # noqa: BLE001 - reported below, with the others
                dead.append(f"load {load}: {selector} opened nothing")
            page.evaluate(CLOSE)
        assert page.console_errors == []
    assert dead == []


BUSY = """() => ({
  busy: ['#side', '#stage', '#code']
    .map((s) => document.querySelector(s).getAttribute('aria-busy')),
  inert: document.querySelector('#layout').inert,
  disabled: ['#btn-save', '#btn-save-as', '#btn-duplicate', '#btn-delete', '#btn-help']
    .map((s) => document.querySelector(s).disabled),
  status: document.querySelector('#boot-status').hidden ? null
    : document.querySelector('#boot-status').textContent.trim(),
})"""


def test_the_page_says_it_is_busy_until_boot_is_done(fresh, server) -> None:  # noqa: ANN001
    page = fresh()
    # Hold the schema back: the page is caught mid-boot, as a slow server would leave it.
    held = []
    page.route("**/api/schema", lambda route: held.append(route))
    page.goto(f"{server.url}/#cel-two-tone-teapot")
    while not held:
        page.wait_for_timeout(100)
    state = page.evaluate(BUSY)
    assert state["busy"] == ["true", "true", "true"]
    assert state["inert"] is True
    assert state["disabled"] == [True] * 5
    assert state["status"] and "Loading" in state["status"]
    held[0].continue_()
    page.wait_for_function(LIVE)
    state = page.evaluate(BUSY)
    assert state == {
        "busy": ["false", "false", "false"],
        "inert": False,
        "disabled": [False] * 5,
        "status": None,
    }
    assert page.console_errors == []


def test_a_failed_boot_fetch_says_what_failed_and_retries(fresh, server) -> None:  # noqa: ANN001
    page = fresh()
    failures = {"left": 1}

    def fail_once(route):  # noqa: ANN001, ANN202
        if failures["left"]:
            failures["left"] -= 1
            route.fulfill(
                status=503,
                content_type="application/json",
                body='{"detail": {"error": "busy", "message": "renderer restarting"}}',
            )
        else:
            route.continue_()

    page.route("**/api/techniques", fail_once)
    page.goto(f"{server.url}/#cel-two-tone-teapot")
    status = page.locator("#boot-status")
    retry = page.locator("#boot-retry")
    retry.wait_for(state="visible", timeout=15_000)
    text = status.text_content()
    assert "/api/techniques" in text and "503" in text, text
    assert page.evaluate("document.querySelector('#layout').inert") is True
    retry.click()
    page.wait_for_function(LIVE)
    assert status.is_hidden()
    assert doc_get(page, "name") == "cel-two-tone-teapot"


# The preview's bars, row by row: each element's top, and the empty bands between the top bar and
# the image region (a line of the bars with nothing in it).
BARS = """() => {
  const box = (el) => el.getBoundingClientRect();
  // Rows of a bar: its children in order of their tops, a new row where one starts below the
  // bottom of the row before.
  const rows = (bar) => {
    const kids = [...bar.children].filter((el) => el.offsetParent && box(el).height > 0
      && !el.matches('.spacer, .sep')).map(box).sort((a, b) => a.top - b.top);
    let n = 0, bottom = -Infinity;
    for (const r of kids) {
      if (r.top >= bottom - 1) { n++; bottom = r.bottom; } else bottom = Math.max(bottom, r.bottom);
    }
    return n;
  };
  const stage = document.querySelector('.stage-bar');
  const inspect = document.querySelector('#inspect-bar');
  const top = box(document.querySelector('#topbar')).bottom;
  const preview = box(document.querySelector('#preview')).top;
  // Each line of pixels from the top bar down to the preview: one that crosses nothing a person
  // can see (a control, a label, some text) is empty; the longest run of them is the band.
  const bare = '.stage-bar, .inspect-bar, .inspect-readouts, #stage';
  const shows = (el) => el && (el.closest('button, select, input, label')
    || (el.textContent.trim() !== '' && !el.matches(bare)));
  let run = 0, longest = 0;
  const left = box(stage).left + 4, right = box(stage).right - 4;
  for (let y = top + 1; y < preview; y += 1) {
    let hit = false;
    for (let x = left; x < right && !hit; x += 6) {
      hit = Boolean(shows(document.elementFromPoint(x, y)));
    }
    run = hit ? 0 : run + 1;
    longest = Math.max(longest, run);
  }
  return { stageRows: rows(stage), inspectRows: rows(inspect),
           previewBelowTopBar: Math.round(preview - top), emptyBand: longest };
}"""


def test_the_preview_toolbars_do_not_wrap_at_1280_and_leave_no_empty_band(page, server) -> None:  # noqa: ANN001
    open_app(page, server, "cel-two-tone-teapot")
    bars = page.evaluate(BARS)
    assert bars["stageRows"] == 1, bars
    assert bars["inspectRows"] <= 2, bars  # its controls, then one line of readouts
    # Only the bars' padding and borders between the rows, never a blank line of text's height.
    assert bars["emptyBand"] <= 10, bars
