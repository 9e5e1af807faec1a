"""What each output format costs beside the 8-bit PNG: the worker's whole job (render,
readback, encode) and the encode alone, and the file's size, for the HDR bloom preset at 512²
(its final target is rgba16f: the EXR is half floats) and its 8-bit depth and normal views
(16-bit PNG of the G-buffer). In one process (no server), through the worker's own handler;
rounds alternate the formats so a noisy machine slows all alike; medians.
Run: .venv/bin/python bench/image_formats.py [--rounds N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

PRESET = json.loads((ROOT / "presets" / "post-hdr-bloom-aces-teapot.json").read_text())
CASES = [  # (label, op, target, format, quality)
    ("png (8-bit)", "render", "final", None, None),
    ("jpeg q90", "image", "final", "jpeg", None),
    ("webp lossless", "image", "final", "webp", None),
    ("webp q80", "image", "final", "webp", 80),
    ("tiff (deflate)", "image", "final", "tiff", None),
    ("exr (half, zip)", "image", "final", "exr", None),
    ("png16 normal", "image", "normal", "png16", None),
    ("png16 depth", "image", "depth", "png16", None),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()

    from server.config import get_settings
    from server.worker.process import handle, start_renderer
    from server.worker.protocol import WorkerConfig

    config = WorkerConfig.from_settings(get_settings())
    renderer = start_renderer(config)
    print(f"renderer: {renderer.ctx.info['GL_RENDERER']}, {PRESET['size'][0]}² px")
    jobs = []
    for label, op, target, fmt, quality in CASES:
        job = {"op": op, "preset": PRESET, "target": target, "time": 0.0}
        if op == "image":
            job.update(format=fmt, quality=quality)
        jobs.append((label, job))
    wall: dict[str, list[float]] = {label: [] for label, _ in jobs}
    encode: dict[str, list[float]] = {label: [] for label, _ in jobs}
    size: dict[str, int] = {}
    for label, job in jobs:  # warm-up: programs, meshes, targets
        assert handle(renderer, job, config)["ok"], label
    for _ in range(args.rounds):
        for label, job in jobs:
            start = time.perf_counter()
            reply = handle(renderer, job, config)
            wall[label].append((time.perf_counter() - start) * 1000.0)
            encode[label].append(reply["encode_ms"])
            size[label] = len(reply["png"] if job["op"] == "render" else reply["data"])
    base = statistics.median(wall["png (8-bit)"])
    print(f"{'format':<16} {'job ms':>8} {'vs png':>7} {'encode ms':>10} {'bytes':>9}")
    for label, _ in jobs:
        w = statistics.median(wall[label])
        print(
            f"{label:<16} {w:>8.1f} {w / base:>6.2f}x {statistics.median(encode[label]):>10.1f}"
            f" {size[label]:>9,}"
        )


if __name__ == "__main__":
    main()
