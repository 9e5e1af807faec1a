"""Nothing clips: at 1024×700, 1280×800 and 1920×1080, with the editor as
narrow and as wide as the splitter allows (and a width remembered from a wider window), every
button and menu in the header, the preview's toolbar, the editor's tab bar and its footer lies
inside the window and is the element found at its centre and its corners (nothing covers it);
labels that can be cut off carry the full name on hover."""

from __future__ import annotations

import pytest

from .pageutil import open_app

SIZES = [(1024, 700), (1280, 800), (1920, 1080)]

# Every control in the bars, each checked at its centre and just inside its four corners.
CLIPPED = """() => {
  const bars = '#topbar, .stage-bar, #inspect-bar, .tabs-bar, .code-foot';
  const els = [...document.querySelectorAll(bars)].flatMap((bar) =>
    [...bar.querySelectorAll('button, select, a[href], input')]);
  const out = [];
  for (const el of els) {
    if (el.closest('[hidden]') || getComputedStyle(el).display === 'none') continue;
    const r = el.getBoundingClientRect();
    const name = el.id || el.getAttribute('aria-label') || el.textContent.trim();
    if (r.width < 1 || r.height < 1) { out.push(`${name}: no size`); continue; }
    if (r.left < 0 || r.top < 0 || r.right > innerWidth || r.bottom > innerHeight) {
      out.push(`${name}: outside the window ${JSON.stringify(r)}`);
      continue;
    }
    const points = [[r.left + r.width / 2, r.top + r.height / 2], [r.left + 2, r.top + 2],
      [r.right - 2, r.top + 2], [r.left + 2, r.bottom - 2], [r.right - 2, r.bottom - 2]];
    for (const [x, y] of points) {
      const hit = document.elementFromPoint(x, y);
      if (!hit || !(hit === el || el.contains(hit))) {
        const by = hit?.id || hit?.className || hit?.tagName;
        out.push(`${name}: covered at ${Math.round(x)},${Math.round(y)} by ${by}`);
        break;
      }
    }
  }
  return out;
}"""


def splitter_to(page, extreme: str) -> None:  # noqa: ANN001
    """Drive the splitter with its keys (Shift+arrow, 80 px a press) to the end it stops at."""
    page.locator("#splitter").focus()
    key = "Shift+ArrowLeft" if extreme == "wide" else "Shift+ArrowRight"
    for _ in range(30):
        before = page.evaluate("document.querySelector('#code').getBoundingClientRect().width")
        page.keyboard.press(key)
        after = page.evaluate("document.querySelector('#code').getBoundingClientRect().width")
        if after == before:
            return
    raise AssertionError("the splitter did not stop")


@pytest.mark.parametrize(("width", "height"), SIZES)
def test_every_control_is_visible_and_clickable_at_both_splitter_extremes(
    browser, server, width: int, height: int
) -> None:  # noqa: ANN001
    context = browser.new_context(viewport={"width": width, "height": height})
    try:
        page = context.new_page()
        # A preset with an edge pass: more tabs (its shader files) and a longer target menu.
        open_app(page, server, "gooch-illustration-part")
        problems = {}
        for extreme in ("narrow", "wide"):
            splitter_to(page, extreme)
            problems[extreme] = page.evaluate(CLIPPED)
        # The widest editor is remembered; a reload in the same window keeps it within bounds.
        page.reload()
        open_app(page, server, "gooch-illustration-part")
        problems["reloaded wide"] = page.evaluate(CLIPPED)
        assert problems == {"narrow": [], "wide": [], "reloaded wide": []}
        tabs = page.locator("#tabs [role=tab]").count()
        assert tabs >= 4, "the edge pass's files should be tabs too"
    finally:
        context.close()


def test_a_width_remembered_from_a_wider_window_clips_nothing(browser, server) -> None:  # noqa: ANN001
    context = browser.new_context(viewport={"width": 1024, "height": 700})
    try:
        page = context.new_page()
        page.add_init_script("localStorage.setItem('toonlab.codeWidth', '1400')")
        open_app(page, server)
        assert page.evaluate(CLIPPED) == []
        # The separator says where it is (ARIA), within the bounds it gives.
        bar = page.locator("#splitter")
        now = int(bar.get_attribute("aria-valuenow"))
        assert (
            int(bar.get_attribute("aria-valuemin"))
            <= now
            <= int(bar.get_attribute("aria-valuemax"))
        )
    finally:
        context.close()


def test_names_that_can_be_cut_off_carry_the_full_name(page, server) -> None:  # noqa: ANN001
    name = "ink-shell-outline-normals-cube"
    open_app(page, server, name)
    assert name in page.locator("#doc-name").get_attribute("title")
    item = page.locator(f'#preset-list li[data-name="{name}"]')
    assert item.get_attribute("title").startswith(name)
    # Parameter labels wrap instead of being cut: none is narrower than its text.
    cut = page.evaluate(
        """() => [...document.querySelectorAll('.field > label')]
          .filter((l) => l.offsetParent && l.scrollWidth > l.clientWidth + 1)
          .map((l) => l.textContent)"""
    )
    assert cut == []
