"""Page boot: a fresh load of the page in Chromium at 1280×800 → the page wired
(``window.toonlab`` set), → its actions enabled (Save as… not disabled, the page not busy), →
the first frame live, for this checkout's web/ and another copy of it (``--web DIR``, e.g. the
parent commit's, from ``git archive COMMIT web | tar -x -C DIR``), each on its own server over
the same presets, loads alternating between the two.

    PYTHONPATH=. python bench/page_boot.py --web /tmp/parent/web [--loads 8]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from playwright.sync_api import sync_playwright  # noqa: E402

from server.devserver import CHROMIUM, CHROMIUM_ARGS, dev_server  # noqa: E402

# Each milestone as the page shows it; polled every 10 ms from the navigation's commit.
MILESTONES = {
    "wired": "() => Boolean(window.toonlab)",
    "actions enabled": "() => Boolean(window.toonlab) && !document.querySelector('#btn-save-as')"
    ".disabled && document.querySelector('#stage').getAttribute('aria-busy') !== 'true'",
    "first frame": "() => document.querySelector('#preview')?.dataset.state === 'live'",
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--web", type=Path, required=True, help="the other web/ folder")
    parser.add_argument("--loads", type=int, default=8, help="fresh loads of each page")
    parser.add_argument("--preset", default="cel-two-tone-teapot")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="page-boot-"))
    pages = {"this web/": ROOT / "web", f"--web {args.web}": args.web.resolve()}
    times: dict[str, dict[str, list[float]]] = {k: {m: [] for m in MILESTONES} for k in pages}
    try:
        shutil.copytree(ROOT / "presets", tmp / "presets")
        with ExitStack() as stack, sync_playwright() as p:
            urls = {}
            for i, (name, web) in enumerate(pages.items()):
                env = {
                    "TOONLAB_WEB_DIR": str(web),
                    "TOONLAB_PRESETS_DIR": str(tmp / "presets"),
                    "TOONLAB_UPLOADS_DIR": str(tmp / f"uploads-{i}"),
                }
                urls[name] = stack.enter_context(dev_server(env, tmp / f"server-{i}.log")).url
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
            for _ in range(args.loads):
                for name, url in urls.items():
                    context = browser.new_context(viewport={"width": 1280, "height": 800})
                    page = context.new_page()
                    t0 = time.perf_counter()
                    page.goto(f"{url}/#{args.preset}", wait_until="commit")
                    for milestone, predicate in MILESTONES.items():
                        page.wait_for_function(predicate, timeout=60_000, polling=10)
                        times[name][milestone].append((time.perf_counter() - t0) * 1000)
                    context.close()
            browser.close()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{args.loads} fresh loads of #{args.preset} each, alternating; median (min-max) ms:")
    for name, row in times.items():
        cells = [
            f"{m} {statistics.median(v):.0f} ({min(v):.0f}-{max(v):.0f})" for m, v in row.items()
        ]
        print(f"  {name}: " + ", ".join(cells))


if __name__ == "__main__":
    main()
