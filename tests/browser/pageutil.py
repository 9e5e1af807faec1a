"""What the browser tests do to the page: open it, wait for painted frames, read pixels.

The page marks the preview with data-seq (the sequence number of the frame on screen) and
data-state (waiting, live or stale); window.toonlab exposes the live objects read-only."""

from __future__ import annotations

import base64
import io

import numpy as np
from PIL import Image
from playwright.sync_api import TimeoutError as PlaywrightTimeout

# How long any wait in the browser tests may take. Waits end as soon as their condition holds,
# so this only matters on a loaded machine (seen: a 20 s wait missed once while a second test
# suite shared the 2 cores).
WAIT_MS = 45_000


def open_app(page, server, preset: str | None = None) -> int:  # noqa: ANN001
    """Load the page (optionally at #preset) and wait for its first live frame; returns its seq."""
    page.goto(f"{server.url}/" + (f"#{preset}" if preset else ""))
    page.wait_for_function(
        "() => { const p = document.querySelector('#preview');"
        " return p && p.dataset.state === 'live' && Number(p.dataset.seq) >= 0"
        " && window.toonlab && window.toonlab.tabs.files.length > 0"
        " && !window.toonlab.targetMenu.pending; }"
    )
    if preset:
        page.wait_for_function("(n) => window.toonlab.doc.name === n", arg=preset)
    return frame_seq(page)


def target_options(page) -> list[str]:  # noqa: ANN001
    """The pass inspector's menu, once the page has its list for the open preset."""
    page.wait_for_function("() => !window.toonlab.targetMenu.pending")
    return page.eval_on_selector_all("#target-select option", "os => os.map((o) => o.value)")


def frame_seq(page) -> int:  # noqa: ANN001
    return int(page.get_attribute("#preview", "data-seq"))


def wait_new_frame(page, after: int, timeout: float = WAIT_MS) -> int:  # noqa: ANN001
    """Wait until a frame newer than `after` is painted and nothing newer is pending."""
    _wait_preview(
        page,
        "(after) => { const p = document.querySelector('#preview');"
        " return p.dataset.state === 'live' && Number(p.dataset.seq) > after; }",
        after,
        timeout,
    )
    return frame_seq(page)


def wait_settled(page, timeout: float = WAIT_MS) -> int:  # noqa: ANN001
    """Wait until the frame on screen answers the newest state sent (the page is caught up)."""
    _wait_preview(
        page,
        "() => { const t = window.toonlab; const p = document.querySelector('#preview');"
        " return p.dataset.state === 'live' && t.live.pendingSince === null"
        " && Number(p.dataset.seq) === t.stream.seq && !t.targetMenu.pending; }",
        None,
        timeout,
    )
    return frame_seq(page)


def _wait_preview(page, predicate: str, arg: object, timeout: float) -> None:  # noqa: ANN001
    """wait_for_function, but a timeout says where the preview stood (which frame is up,
    which state was sent last, the status line), so a failure in CI can be explained."""
    try:
        page.wait_for_function(predicate, arg=arg, timeout=timeout)
    except PlaywrightTimeout:
        where = page.evaluate(
            "() => { const t = window.toonlab; const p = document.querySelector('#preview');"
            " const s = document.querySelector('#preview-status');"
            " return { state: p.dataset.state, painted: p.dataset.seq, sent: t.stream.seq,"
            " pending: t.live.pendingSince, connection: t.stream.state,"
            " status: s.hidden ? null : s.textContent,"
            " recent: t.preview.stats.log.slice(-5) }; }"
        )
        raise AssertionError(
            f"the preview did not get there in {timeout:.0f} ms: {where}"
        ) from None


def canvas_pixels(page) -> np.ndarray:  # noqa: ANN001
    """The preview canvas as (H, W, 3) uint8, read back through toDataURL."""
    url = page.evaluate("document.querySelector('#frame').toDataURL('image/png')")
    data = base64.b64decode(url.split(",", 1)[1])
    with Image.open(io.BytesIO(data)) as img:
        return np.asarray(img.convert("RGB"))


def png_pixels(data: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(data)) as img:
        return np.asarray(img.convert("RGB"))


def screen_pixels(page, clip: dict, **options: object) -> np.ndarray:  # noqa: ANN001
    """What the screen shows in ``clip`` (CSS px: x, y, width, height), as RGB, animations
    stopped; ``options`` go to Playwright's screenshot (e.g. caret="hide")."""
    box = {k: clip[k] for k in ("x", "y", "width", "height")}
    return png_pixels(page.screenshot(clip=box, animations="disabled", **options))


def differs(a: np.ndarray, b: np.ndarray, min_fraction: float = 0.002) -> bool:
    """More than `min_fraction` of the pixels changed (a real change, not noise)."""
    if a.shape != b.shape:
        return True
    changed = np.any(np.abs(a.astype(int) - b.astype(int)) > 8, axis=-1)
    return changed.mean() > min_fraction


def field(page, path: str):  # noqa: ANN001, ANN201
    """The control row for a preset path such as 'material.params.threshold'."""
    return page.locator(f'.field[data-path="{path}"]')


def drag_slider(page, path: str, fraction: float) -> None:  # noqa: ANN001
    """Drag a slider's thumb with the mouse to `fraction` (0..1) of its track."""
    press_slider(page, path, fraction)
    page.mouse.up()


def press_slider(page, path: str, fraction: float) -> None:  # noqa: ANN001
    """Press a slider's thumb and move it to `fraction` of its track; the button stays down."""
    slider = field(page, path).locator('input[type="range"]')
    box = slider.bounding_box()
    assert box, f"no slider for {path}"
    value = float(slider.input_value())
    lo = float(slider.get_attribute("min"))
    hi = float(slider.get_attribute("max"))
    y = box["y"] + box["height"] / 2
    thumb = min(16.0, box["width"] / 4)  # the thumb's centre travels the width less the thumb
    track = box["width"] - thumb
    start = box["x"] + thumb / 2 + track * (value - lo) / (hi - lo)
    end = box["x"] + thumb / 2 + track * fraction
    page.mouse.move(start, y)
    page.mouse.down()
    page.mouse.move(end, y, steps=8)


def doc_get(page, path: str):  # noqa: ANN001, ANN201
    return page.evaluate(
        "(path) => path.split('.')"
        ".reduce((o, k) => (o == null ? o : o[k]), window.toonlab.doc.preset)",
        path,
    )


def editor_line_of(page, path: str, needle: str) -> int:  # noqa: ANN001
    """1-based number of the first line of an open tab's text containing `needle`."""
    text = page.evaluate("(p) => window.toonlab.editor.getText(p)", path)
    for i, line in enumerate(text.split("\n"), start=1):
        if needle in line:
            return i
    raise AssertionError(f"{needle!r} not in {path}")


def lint_marker_lines(page, path: str) -> list[int]:  # noqa: ANN001
    """Line numbers (as the gutter shows them) beside which the lint gutter has an error marker:
    found by geometry, so it checks what a person sees, not the editor's internal state."""
    return page.evaluate(
        """(path) => {
          const host = document.querySelector(`.cm-host[data-path="${path}"]`);
          const numbers = [...host.querySelectorAll('.cm-lineNumbers .cm-gutterElement')];
          const markers = [...host.querySelectorAll('.cm-gutter-lint .cm-lint-marker-error')];
          return markers.map((m) => {
            const r = m.getBoundingClientRect();
            const mid = (r.top + r.bottom) / 2;
            const row = numbers.find((n) => {
              const b = n.getBoundingClientRect();
              return b.height > 0 && b.top <= mid && mid <= b.bottom;
            });
            return row ? Number(row.textContent) : -1;
          });
        }""",
        path,
    )
