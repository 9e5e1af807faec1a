"""Hatching on the page: its controls come from its schema alone, a change
re-renders the preview, and the TAM is in the pass inspector's menu."""

from __future__ import annotations

from .pageutil import canvas_pixels, differs, field, open_app, target_options, wait_settled

P = "material.params"


def test_hatching_controls_drive_the_preview_and_the_tam_is_a_target(page, server) -> None:  # noqa: ANN001
    open_app(page, server, "hatching-teapot")
    wait_settled(page)
    for name in ("mode", "tones", "tam_size", "stroke_width", "angle", "cross_from", "seed"):
        assert field(page, f"{P}.{name}").count() == 1, name
    # The integer enum offers its sizes; the blended planes' sharpness waits for its projection.
    sizes = page.eval_on_selector_all(
        f'.field[data-path="{P}.tam_size"] select option', "os => os.map((o) => o.textContent)"
    )
    assert sizes == ["64", "128", "256", "512"]
    assert "inactive" in (field(page, f"{P}.sharpness").get_attribute("class") or "")
    assert "hatching.tam" in target_options(page)
    before = canvas_pixels(page)
    page.select_option(f'.field[data-path="{P}.mode"] select', label="threshold")
    wait_settled(page)
    assert differs(before, canvas_pixels(page))
