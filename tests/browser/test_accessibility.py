"""Accessible: an axe-core scan (tests/browser/vendor/axe.min.js, vendored by
scripts/build-axe.sh) of the page in each main state finds no serious or critical violation, and
every interactive element has an accessible name."""

from __future__ import annotations

from pathlib import Path

import pytest

from .pageutil import open_app, wait_settled

AXE = Path(__file__).parent / "vendor" / "axe.min.js"
EDGES = '.tech-list[data-path="edges"]'

SCAN = """async () => {
  const r = await axe.run(document, { resultTypes: ['violations'] });
  return r.violations
    .filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${v.impact} ${v.id}: ${v.help} at `
      + v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join(', '));
}"""

# Every visible control a person can reach has a name (what a screen reader says for it).
UNNAMED = """() => {
  const labelled = (el) => el.labels && el.labels.length && el.labels[0].textContent.trim();
  const name = (el) => el.getAttribute('aria-label') || el.getAttribute('aria-labelledby')
    || el.getAttribute('title') || labelled(el)
    || (el.tagName !== 'INPUT' && el.tagName !== 'SELECT' && el.textContent.trim());
  const sel = 'button, input, select, textarea, a[href], [tabindex]:not([tabindex="-1"]),'
    + ' [role="option"], [role="tab"], [contenteditable="true"]';
  return [...document.querySelectorAll(sel)]
    .filter((el) => el.type !== 'hidden' && el.getClientRects().length && !el.closest('[inert]'))
    .filter((el) => !name(el))
    .map((el) => el.outerHTML.slice(0, 120));
}"""


def scan(page) -> list[str]:  # noqa: ANN001
    if not page.evaluate("() => typeof window.axe === 'object'"):
        # Through the debugger, not a <script>: the page's CSP allows only its own scripts.
        page.evaluate(AXE.read_text() + "\n;0")
    return page.evaluate(SCAN)


def unnamed(page) -> list[str]:  # noqa: ANN001
    return page.evaluate(UNNAMED)


@pytest.fixture
def app(page, server):  # noqa: ANN001, ANN201
    open_app(page, server, "cel-two-tone-teapot")
    return page


def test_default_state(app) -> None:  # noqa: ANN001
    assert scan(app) == []
    assert unnamed(app) == []
    # The editor's text area has a name (CodeMirror's content element is the textbox).
    content = app.locator(".cm-host:not([hidden]) .cm-content")
    assert content.get_attribute("aria-label") == "GLSL source: cel/cel.frag"


def test_with_a_dialog_open(app) -> None:  # noqa: ANN001
    app.locator("#btn-help").click()
    app.locator("#dlg-help").wait_for(state="visible")
    assert scan(app) == []
    app.keyboard.press("Escape")
    app.locator("#btn-delete").click()
    app.locator("#dlg-confirm").wait_for(state="visible")
    assert scan(app) == []
    app.locator("#dlg-confirm button[value=cancel]").click()


def test_with_an_edge_entry_added(app) -> None:  # noqa: ANN001
    app.locator(f"{EDGES} select.tech-pick").select_option("explicit_edges")
    app.locator(f"{EDGES} button.tech-add").click()
    app.locator(f"{EDGES} .tech-entry").first.wait_for()
    wait_settled(app)
    assert scan(app) == []
    assert unnamed(app) == []


def test_with_an_error_shown(app) -> None:  # noqa: ANN001
    app.evaluate("() => window.toonlab.doc.set(['size'], [5, 5])")
    app.wait_for_function("() => document.querySelector('#preview').dataset.state === 'stale'")
    app.locator("#preview-status").wait_for(state="visible")
    assert scan(app) == []
    assert unnamed(app) == []


MODERATE = """async () => {
  const r = await axe.run(document, { resultTypes: ['violations'] });
  return r.violations.filter((v) => v.impact !== 'minor')
    .map((v) => `${v.impact} ${v.id}: ${v.help}`);
}"""


def test_the_page_has_its_h1_and_no_moderate_finding(app) -> None:  # noqa: ANN001
    scan(app)  # loads axe
    assert app.evaluate(MODERATE) == []
    heading = app.locator("h1")
    assert heading.count() == 1 and heading.inner_text() == "toonlab"
