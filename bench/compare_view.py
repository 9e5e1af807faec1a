"""The page's compare view: the cost of one verdict in Chromium, web/js/image-rule.js
(regress's comparison, ported) against the old per-pixel rule (the last commit with it, 4ad5899's
web/js/pixel-rule.js, read with ``git show``, loaded from a Blob URL), alternating, on frames
of 512² and 1024²: every pixel's three channels differ (the low-pass's worst case), a 40² block
differs, or the frames are identical (nothing to blur).

    PYTHONPATH=. python bench/compare_view.py [--runs 5] [--old-ref 4ad5899]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from playwright.sync_api import sync_playwright  # noqa: E402

from server.devserver import CHROMIUM, CHROMIUM_ARGS, dev_server  # noqa: E402

# Two RGBA frames of size²: a pattern and the same a pixel apart plus a faint tint (whole: the
# low-pass blurs the whole frame), or with a 40² block changed (local: it blurs that block's
# surroundings), or the same frame twice; then `runs` timings of each rule, alternating.
TIME_BOTH = """async ([size, mode, runs, oldSource]) => {
  const { compareImages } = await import('/js/image-rule.js');
  const old = await import(URL.createObjectURL(new Blob([oldSource], { type: 'text/javascript' })));
  const frame = (shift, tint) => {
    const data = new Uint8ClampedArray(size * size * 4);
    for (let y = 0; y < size; y += 1) for (let x = 0; x < size; x += 1) {
      const i = (y * size + x) * 4, u = x + shift;
      data[i] = 128 + 100 * Math.sin(u / 9) + tint;
      data[i + 1] = 128 + 100 * Math.cos(y / 13) + tint;
      data[i + 2] = ((u >> 5) + (y >> 5)) % 2 ? 200 + tint : 40 + tint;
      data[i + 3] = 255;
    }
    return { width: size, height: size, data };
  };
  const a = frame(0, 0), b = mode === 'same' ? a : mode === 'whole' ? frame(1, 3) : frame(0, 0);
  if (mode === 'local') for (let y = 100; y < 140; y += 1) for (let x = 100; x < 140; x += 1) {
    for (let c = 0; c < 3; c += 1) b.data[(y * size + x) * 4 + c] += 20;
  }
  const times = { new: [], old: [] };
  for (let r = 0; r < runs; r += 1) {
    let t = performance.now(); compareImages(a, b); times.new.push(performance.now() - t);
    t = performance.now(); old.comparePixels(a, b); times.old.push(performance.now() - t);
  }
  return times;
}"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument(
        "--old-ref", default="4ad5899", help="a commit with the old web/js/pixel-rule.js"
    )
    args = parser.parse_args()
    old = subprocess.run(
        ["git", "show", f"{args.old_ref}:web/js/pixel-rule.js"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    tmp = Path(tempfile.mkdtemp(prefix="compare-view-"))
    env = {"TOONLAB_UPLOADS_DIR": str(tmp / "uploads")}
    with dev_server(env, tmp / "server.log") as dev, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        page = browser.new_page()
        page.goto(f"{dev.url}/healthz")  # a document of the page's origin, no preview running
        print(f"{'frame':>12}  {'image-rule.js ms':>18}  {'old pixel-rule.js ms':>22}")
        for size in (512, 1024):
            for mode in ("whole", "local", "same"):
                t = page.evaluate(TIME_BOTH, [size, mode, args.runs, old])
                label = f"{size}² {mode}"
                new_ms, old_ms = (statistics.median(t[k][1:] or t[k]) for k in ("new", "old"))
                print(f"{label:>12}  {new_ms:>18.0f}  {old_ms:>22.1f}")
        browser.close()


if __name__ == "__main__":
    main()
