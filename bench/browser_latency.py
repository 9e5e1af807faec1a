"""Browser latency and throughput of the live preview, beside the in-process floor.

    PYTHONPATH=. python bench/browser_latency.py [--changes 60] [--drag-seconds 8] [--json out.json]

The reference scene: two-tone cel (cel-two-tone-teapot) at 512x512 on builtin:teapot detail 32
(65,280 triangles). Three measurements, one after the other so that they never share the CPU:

1. floor: render + PNG encode in this process (the renderer the worker runs, no worker, no
   HTTP, no browser), the threshold changed before every frame: the least a frame can cost.
2. latency: in Chromium, a change to the threshold slider (its input event, as a drag makes it)
   to the new frame drawn on the page's canvas (decoded and drawn; the screen shows it at the
   next vsync), one change at a time from idle; median and p95.
3. sustained fps: the slider moved on every animation frame (60 Hz, like a mouse drag) for a
   few seconds; frames painted per second. Latest wins, so the rate is the pipeline's, with
   no backlog. Measured twice: full quality (no pointer held: the same scene as the floor), then
   as a person's drag with the pointer held, when the page asks for drafts (no multisampling).

Targets: p95 latency <= 2x the floor's frame time; sustained fps >= 0.9 / floor.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from bench.reference import NAME, reference_preset  # noqa: E402
from server.devserver import CHROMIUM, CHROMIUM_ARGS, dev_server  # noqa: E402


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    k = (len(ordered) - 1) * q
    lo, hi = int(k), min(int(k) + 1, len(ordered) - 1)
    return ordered[lo] + (ordered[hi] - ordered[lo]) * (k - lo)


def measure_floor(frames: int) -> dict:
    """Render + encode in process, as the worker does it, changing a parameter every frame."""
    from server.config import get_settings
    from server.pipeline import build_graph
    from server.preset import Preset
    from server.render.gl_context import create_context
    from server.render.png import encode_png
    from server.render.renderer import Renderer

    settings = get_settings()
    ctx = create_context()
    with tempfile.TemporaryDirectory() as tmp:
        renderer = Renderer(ctx, REPO / "shaders", Path(tmp), Path(tmp), planner=build_graph)
        base = reference_preset()
        times, render, encode = [], [], []
        for i in range(frames + 5):
            base["material"]["params"]["threshold"] = 0.3 + 0.4 * ((i * 7) % 10) / 10
            preset = Preset.model_validate(base)
            t0 = time.perf_counter()
            frame = renderer.render(preset)
            t1 = time.perf_counter()
            encode_png(frame.pixels, settings.png_compress_level)
            t2 = time.perf_counter()
            if i >= 5:  # the first frames build the mesh and programs
                times.append((t2 - t0) * 1000)
                render.append((t1 - t0) * 1000)
                encode.append((t2 - t1) * 1000)
        triangles = renderer.mesh("builtin:teapot", 32).triangle_count
        renderer.cache.release()
    ctx.release()
    ms = statistics.median(times)
    return {
        "frame_ms_median": ms,
        "render_ms_median": statistics.median(render),
        "encode_ms_median": statistics.median(encode),
        "fps": 1000 / ms,
        "triangles": triangles,
    }


def server_env(tmp: Path) -> dict[str, str]:
    """Settings for a server whose only preset is the reference scene."""
    presets = tmp / "presets"
    presets.mkdir()
    (presets / f"{NAME}.json").write_text(json.dumps(reference_preset(), indent=2))
    return {
        "TOONLAB_PRESETS_DIR": str(presets),
        "TOONLAB_UPLOADS_DIR": str(tmp / "uploads"),
        "TOONLAB_MESHES_DIR": str(tmp / "meshes"),
    }


SLIDER = """document.querySelector(
    '.field[data-path="material.params.threshold"] input[type=range]')"""

# One change through the real slider, resolved when its frame is on the canvas.
ONE_CHANGE = (
    """async (value) => {
  const slider = """
    + SLIDER
    + """;
  const preview = document.querySelector('#preview');
  const before = window.toonlab.stream.seq;
  const t0 = performance.now();
  slider.value = String(value);
  slider.dispatchEvent(new Event('input', { bubbles: true }));
  const painted = await new Promise((resolve) => {
    const on = (e) => {
      if (e.detail.seq <= before) return;
      preview.removeEventListener('painted', on);
      resolve(e.detail);
    };
    preview.addEventListener('painted', on);
  });
  const shown = await new Promise((r) => requestAnimationFrame(() => r(performance.now())));
  return { canvas: painted.at - t0, vsync: shown - t0, render_ms: painted.meta.render_ms,
           encode_ms: painted.meta.encode_ms, seq: painted.seq };
}"""
)

# A drag: a new value every animation frame for `seconds`; frames painted in that window.
DRAG = (
    """async (seconds) => {
  const slider = """
    + SLIDER
    + """;
  const preview = document.querySelector('#preview');
  const frames = [];
  const on = (e) => frames.push(e.detail);
  preview.addEventListener('painted', on);
  const start = performance.now();
  let inputs = 0;
  await new Promise((resolve) => {
    const step = (now) => {
      const x = (now - start) / 1000;
      if (x >= seconds) return resolve();
      slider.value = String((0.5 + 0.3 * Math.sin(x * 2.5)).toFixed(3));
      slider.dispatchEvent(new Event('input', { bubbles: true }));
      inputs++;
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  });
  const end = performance.now();
  preview.removeEventListener('painted', on);
  const inWindow = frames.filter((f) => f.at >= start && f.at <= end);
  return { frames: inWindow.length, seconds: (end - start) / 1000, inputs,
           latencies: inWindow.map((f) => f.latency).filter((v) => v !== null),
           server: inWindow.map((f) => f.meta.render_ms + f.meta.encode_ms) };
}"""
)


def open_live_page(p, url: str):  # noqa: ANN001, ANN201  (Playwright objects)
    """Chromium at 1280x800 on the reference preset, once its preview is live and the
    thumbnails and first builds are done: (browser, page)."""
    browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.goto(f"{url}/#{NAME}")
    page.wait_for_function(
        "() => window.toonlab && window.toonlab.doc.name === '" + NAME + "'"
        " && document.querySelector('#preview').dataset.state === 'live'",
        timeout=60_000,
    )
    page.wait_for_timeout(1500)  # thumbnails and the first builds
    return browser, page


def measure_browser(url: str, changes: int, drag_seconds: float) -> dict:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser, page = open_live_page(p, url)
        for i in range(5):  # warm-up
            page.evaluate(ONE_CHANGE, 0.31 + i * 0.01)
        samples = []
        for i in range(changes):
            samples.append(
                page.evaluate(ONE_CHANGE, round(0.3 + 0.4 * ((i * 7) % 20) / 20 + 0.001 * i, 4))
            )
            page.wait_for_timeout(60)  # from idle, each change
        drag = page.evaluate(DRAG, drag_seconds)
        # The same drag as a person's: the pointer held down, so the page asks for drafts
        # (no multisampling) while it lasts (web/js/drafts.js).
        page.evaluate("window.toonlab.live.draft.dragging = true")
        drafted = page.evaluate(DRAG, drag_seconds)
        page.evaluate("window.toonlab.live.draft.dragging = false")
        browser.close()
    canvas = [s["canvas"] for s in samples]
    vsync = [s["vsync"] for s in samples]
    return {
        "latency_ms_median": statistics.median(canvas),
        "latency_ms_p95": percentile(canvas, 0.95),
        "latency_vsync_ms_median": statistics.median(vsync),
        "latency_vsync_ms_p95": percentile(vsync, 0.95),
        "server_render_ms_median": statistics.median(s["render_ms"] for s in samples),
        "server_encode_ms_median": statistics.median(s["encode_ms"] for s in samples),
        "drag_fps": drag["frames"] / drag["seconds"],
        "draft_drag_fps": drafted["frames"] / drafted["seconds"],
        "draft_drag_latency_ms_median": statistics.median(drafted["latencies"])
        if drafted["latencies"]
        else None,
        "drag_inputs_per_s": drag["inputs"] / drag["seconds"],
        "drag_latency_ms_median": statistics.median(drag["latencies"])
        if drag["latencies"]
        else None,
        "drag_latency_ms_p95": percentile(drag["latencies"], 0.95) if drag["latencies"] else None,
        # The worker's render + encode per frame while the browser works beside it.
        "drag_server_ms_median": statistics.median(drag["server"]) if drag["server"] else None,
        "changes": changes,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--changes", type=int, default=60, help="single changes timed from idle")
    parser.add_argument("--drag-seconds", type=float, default=8.0)
    parser.add_argument("--floor-frames", type=int, default=60)
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args()

    floor = measure_floor(args.floor_frames)
    tmp = Path(tempfile.mkdtemp(prefix="toonlab-bench-"))
    try:
        with dev_server(server_env(tmp), tmp / "server.log") as dev:
            live = measure_browser(dev.url, args.changes, args.drag_seconds)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    p95_ratio = live["latency_ms_p95"] / floor["frame_ms_median"]
    fps_ratio = live["drag_fps"] / floor["fps"]
    result = {
        "scene": "cel two-tone, 512x512, builtin:teapot detail 32 "
        f"({floor['triangles']} triangles)",
        "cpus": os.cpu_count(),
        "floor": floor,
        "browser": live,
        "p95_over_floor": p95_ratio,
        "fps_over_floor": fps_ratio,
        "targets_met": {"p95 <= 2x floor": p95_ratio <= 2.0, "fps >= 0.9 floor": fps_ratio >= 0.9},
    }
    print(f"scene: {result['scene']}, {os.cpu_count()} CPUs")
    print(
        f"floor (in process):  {floor['frame_ms_median']:.1f} ms/frame "
        f"(render {floor['render_ms_median']:.1f} + encode {floor['encode_ms_median']:.1f}) "
        f"= {floor['fps']:.1f} fps"
    )
    print(
        f"change -> canvas:    median {live['latency_ms_median']:.1f} ms, "
        f"p95 {live['latency_ms_p95']:.1f} ms  ({p95_ratio:.2f}x floor; target <= 2x)"
    )
    print(
        f"change -> vsync:     median {live['latency_vsync_ms_median']:.1f} ms, "
        f"p95 {live['latency_vsync_ms_p95']:.1f} ms"
    )
    print(
        f"slider drag:         {live['drag_fps']:.1f} fps sustained "
        f"({fps_ratio:.2f} of floor; target >= 0.9), {live['drag_inputs_per_s']:.0f} inputs/s, "
        f"frame latency median {live['drag_latency_ms_median']:.1f} ms"
    )
    print(
        f"drafts while dragging: {live['draft_drag_fps']:.1f} fps sustained "
        f"({live['draft_drag_fps'] / floor['fps']:.2f} of the full-quality floor), frame latency "
        f"median {live['draft_drag_latency_ms_median']:.1f} ms (a person's drag: pointer held)"
    )
    print(
        f"  the worker meanwhile: {live['drag_server_ms_median']:.1f} ms render + encode per frame "
        f"(floor {floor['frame_ms_median']:.1f}; the browser shares the {os.cpu_count()} CPUs)"
    )
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
