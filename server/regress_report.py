"""``regress --report DIR``'s index.html: a page a person triages a regression run in.

One section per preset, failures first (then slow, missing, errors, passes): its baseline
(golden), the actual render and the comparison's map side by side, a wipe (a slider moves the
boundary between golden and actual) and a flicker (the two alternate, or a key switches them),
the renderer of each image, the figures and the reasons it failed. Plain HTML, CSS and a few
lines of script, no network: the images are the files beside it.
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import TYPE_CHECKING

from .atomic import write_atomic

if TYPE_CHECKING:
    from .regress import Outcome

ORDER = {"failed": 0, "slow": 1, "missing": 2, "error": 3, "added": 4, "passed": 5, "updated": 6}

STYLE = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; background: #1d2027; color: #e6e6e6; }
a { color: #8ab4f8; }
h1 { font-size: 1.4em; } h2 { font-size: 1.1em; margin: 0 0 .3em; }
.case { border: 1px solid #3a3f4b; border-radius: 6px; padding: .8em; margin: 1em 0; }
.case.failed, .case.error, .case.missing { border-color: #e05252; }
.case.slow { border-color: #e0b052; }
.status { font-weight: bold; text-transform: uppercase; margin-right: .5em; }
.failed .status, .error .status, .missing .status { color: #ff7b7b; }
.slow .status { color: #ffd27b; } .passed .status, .added .status { color: #7bd88f; }
.row { display: flex; gap: .8em; flex-wrap: wrap; align-items: flex-start; }
figure { margin: 0; } figcaption { font-size: 12px; color: #b0b0b0; max-width: 320px; }
.row img { width: 320px; image-rendering: pixelated; display: block; }
.wipe { position: relative; width: 320px; }
.wipe img { position: absolute; top: 0; left: 0; }
.wipe .top { clip-path: inset(0 calc(100% - var(--wipe, 50%)) 0 0); }
.wipe .base { position: static; }
input[type=range] { width: 320px; }
.views label { display: block; } details > summary { cursor: pointer; color: #b0b0b0; }
.flicker img.hidden { visibility: hidden; }
.flicker { position: relative; width: 320px; cursor: pointer; }
.flicker img + img { position: absolute; top: 0; left: 0; }
ul.reasons { margin: .3em 0; } code { color: #c3e88d; }
table.figures td { padding: 0 .6em 0 0; font-variant-numeric: tabular-nums; }
"""

SCRIPT = """
for (const wipe of document.querySelectorAll('.wipe')) {
  const range = wipe.parentElement.querySelector('input[type=range]');
  const set = () => wipe.style.setProperty('--wipe', range.value + '%');
  range.addEventListener('input', set); set();
}
for (const box of document.querySelectorAll('.flicker')) {
  const [golden, actual] = box.querySelectorAll('img');
  const label = box.parentElement.querySelector('.showing');
  let timer = null;
  const show = (which) => {
    actual.classList.toggle('hidden', which === 'golden');
    label.textContent = which;
    box.dataset.showing = which;
  };
  const toggle = () => show(box.dataset.showing === 'golden' ? 'actual' : 'golden');
  box.addEventListener('click', toggle);
  box.addEventListener('keydown', (e) => {
    if (e.key === ' ' || e.key === 'Enter') { e.preventDefault(); toggle(); }
  });
  const auto = box.parentElement.querySelector('input.auto');
  auto.addEventListener('change', () => {
    clearInterval(timer);
    if (auto.checked) timer = setInterval(toggle, 500);
  });
  show('actual');
}
"""


def _figure(src: str, caption: str, alt: str) -> str:
    return (
        f'<figure><img src="{html.escape(src)}" alt="{html.escape(alt)}">'
        f"<figcaption>{caption}</figcaption></figure>"
    )


def _number(value: object) -> str:
    if value is None:
        return "not counted"
    return f"{value:.4g}" if isinstance(value, float) else html.escape(str(value))


def _case(o: Outcome) -> str:
    e = html.escape
    parts = [
        f'<section class="case {e(o.status)}" id="{e(o.name)}" data-status="{e(o.status)}">',
        f'<h2><span class="status">{e(o.status)}</span>{e(o.name)}</h2>',
        f"<p>{e(o.message)}</p>",
    ]
    if o.reasons:
        parts.append('<ul class="reasons">' + "".join(f"<li>{e(r)}</li>" for r in o.reasons))
        parts.append("</ul>")
    if o.tolerance_reason:
        parts.append(f"<p>own tolerance: {e(o.tolerance_reason)}</p>")
    golden_by = e(o.golden_renderer or "unknown renderer")
    actual_by = e(o.renderer or "unknown renderer")
    images = o.images
    folded = o.status == "passed"  # a pass's images are there, folded away
    if images and folded:
        parts.append("<details><summary>images, wipe and flicker</summary>")
    if images:
        parts.append('<div class="row">')
        if "golden" in images:
            parts.append(
                _figure(
                    images["golden"],
                    f"baseline <code>{e(o.baseline)}</code><br>{golden_by}",
                    f"{o.name} baseline",
                )
            )
        parts.append(_figure(images["actual"], f"actual<br>{actual_by}", f"{o.name} actual"))
        if "diff" in images:
            parts.append(
                _figure(
                    images["diff"],
                    "the comparison's map: red, differs beyond a pixel's "
                    "shift; blue, the local mean moved",
                    f"{o.name} difference map",
                )
            )
        parts.append("</div>")
        if "golden" in images:
            g, a = e(images["golden"]), e(images["actual"])
            parts.append(
                '<div class="row views">'
                f'<div><div class="wipe"><img class="base" src="{g}" alt="wipe: baseline">'
                f'<img class="top" src="{a}" alt="wipe: actual"></div>'
                '<label>wipe: actual on the left <input type="range" min="0" max="100" '
                'value="50" aria-label="wipe position"></label></div>'
                f'<div><div class="flicker" tabindex="0" role="button" '
                f'aria-label="flicker: click or press space to switch">'
                f'<img src="{g}" alt="flicker: baseline"><img src="{a}" alt="flicker: actual">'
                '</div><label><input type="checkbox" class="auto"> flicker every 0.5 s</label> '
                'showing <span class="showing">actual</span></div></div>'
            )
    if images and folded:
        parts.append("</details>")
    if o.figures:
        rows = "".join(
            f"<tr><td>{e(k)}</td><td>{_number(v)}</td></tr>" for k, v in o.figures.items()
        )
        parts.append(f'<table class="figures">{rows}</table>')
    if len(o.baselines) > 1:
        parts.append("<p>approved baselines: " + ", ".join(e(b) for b in o.baselines) + "</p>")
    parts.append("</section>")
    return "\n".join(parts)


def write_html_report(outcomes: list[Outcome], renderer: str, folder: Path) -> Path:
    """Write ``folder/index.html`` for these outcomes (their images are already there)."""
    ordered = sorted(outcomes, key=lambda o: (ORDER.get(o.status, 9), o.name))
    counts: dict[str, int] = {}
    for o in outcomes:
        counts[o.status] = counts.get(o.status, 0) + 1
    summary = ", ".join(
        f"{n} {s}" for s, n in sorted(counts.items(), key=lambda i: ORDER.get(i[0], 9))
    )
    e = html.escape
    toc = "".join(
        f'<li><a href="#{e(o.name)}">{e(o.status)}: {e(o.name)}</a></li>'
        for o in ordered
        if o.status != "passed"
    )
    page = (
        '<!doctype html><html lang="en"><head><meta charset="utf-8">'
        "<title>toonlab regress report</title>"
        f"<style>{STYLE}</style></head><body>"
        "<h1>toonlab regress</h1>"
        f'<p id="summary">{html.escape(summary)}. Renderer now: {html.escape(renderer)}</p>'
        + (f"<ul>{toc}</ul>" if toc else "")
        + "\n".join(_case(o) for o in ordered)
        + f"<script>{SCRIPT}</script></body></html>"
    )
    path = folder / "index.html"
    write_atomic(path, page.encode("utf-8"))  # a full disk leaves the last report, not half
    return path
