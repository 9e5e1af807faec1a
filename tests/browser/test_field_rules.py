"""Controls that explain themselves: what a technique's schema declares
(x-active-when, x-bounds; server/techniques/schema_rules.py) shows at the controls with no page
code per technique."""

from __future__ import annotations

from .pageutil import doc_get, field, open_app, wait_settled

P = "material.params"


def inactive(page) -> dict[str, str]:  # noqa: ANN001
    page.wait_for_timeout(100)  # the rules run on the next animation frame after a change
    return page.evaluate(
        "() => Object.fromEntries([...document.querySelectorAll('.field.inactive')]"
        ".map((e) => [e.dataset.path, e.querySelector('.why')?.textContent]))"
    )


def test_cel_two_tone_conditional_disables_the_inert_fields_with_the_reason(page, server) -> None:  # noqa: ANN001
    open_app(page, server, "cel-two-tone-teapot")
    off = inactive(page)
    for name in ("texture_size", "ramp_texels", "highlight_threshold", "highlight_color"):
        assert f"{P}.{name}" in off, name
        assert field(page, f"{P}.{name}").locator("input").first.is_disabled()
    assert off[f"{P}.texture_size"] == (
        "Used only when method is texture, and mode is two tone or three tone"
    )
    assert f"{P}.threshold" not in off and f"{P}.lit_color" not in off
    # The texture method brings texture_size back, and nothing else.
    page.select_option(f'.field[data-path="{P}.method"] select', label="texture")
    wait_settled(page)
    off = inactive(page)
    assert f"{P}.texture_size" not in off and f"{P}.ramp_texels" in off
    assert not field(page, f"{P}.texture_size").locator("input").first.is_disabled()


def test_a_sibling_limit_narrows_the_slider_and_shows_at_the_field(page, server) -> None:  # noqa: ANN001
    open_app(page, server, "cel-lake-ramp-teapot")
    row = field(page, f"{P}.highlight_texels")
    ramp = doc_get(page, f"{P}.ramp_texels")
    limit = ramp - ramp // 2 - 1
    assert row.locator('input[type="range"]').get_attribute("max") == str(limit)
    assert row.locator(".bound-msg").inner_text().startswith(f"at most {limit}:")
    # A value past the limit typed into the box is marked and not sent.
    box = row.locator('input[type="number"]')
    box.fill(str(limit + 1))
    assert "invalid" in (box.get_attribute("class") or "")
    assert doc_get(page, f"{P}.highlight_texels") != limit + 1
    # Lowering ramp_texels lowers the limit; a value now past it is flagged at the field.
    box.fill(str(limit))
    field(page, f"{P}.ramp_texels").locator('input[type="number"]').fill("6")
    page.wait_for_function(
        "(p) => document.querySelector(`.field[data-path='${p}']`)"
        ".classList.contains('bound-error')",
        arg=f"{P}.highlight_texels",
    )
    assert row.locator('input[type="range"]').get_attribute("max") == "2"
    assert "at most 2" in row.locator(".bound-msg").inner_text()
