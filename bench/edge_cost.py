"""What each inking method costs: the reference scene (bench/reference.py: two-tone cel, 512x512,
4x MSAA, teapot at detail 32) with one edge entry, against the same frame with no edges.

In one process (render + readback, no PNG, no server), after a warm-up that builds every
program and buffer. Rounds alternate between the methods so that a noisy machine slows all of
them alike; the figure is the median frame time of each, and its ratio to the no-edge frame.
Run: .venv/bin/python bench/edge_cost.py [--rounds N]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.reference import (  # noqa: E402
    alternating_rounds,
    in_process_renderer,
    reference_preset,
)
from server.preset import Preset  # noqa: E402

METHODS: dict[str, list[dict]] = {
    "none": [],
    "surface_angle": [{"technique": "surface_angle"}],
    "backface (slope)": [{"technique": "backface", "params": {"bias": "slope"}}],
    "backface (constant)": [{"technique": "backface", "params": {"bias": "constant"}}],
    "edge_expansion": [{"technique": "edge_expansion"}],
    "shell": [{"technique": "shell"}],
    "sobel": [{"technique": "sobel"}],
    "explicit_edges": [{"technique": "explicit_edges"}],
}
GOALS = {"sobel": 2.0}  # image processing may take twice the frame; every other method 1.5x


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()

    from server.render.gl_context import describe

    renderer = in_process_renderer()
    presets = {}
    for name, edges in METHODS.items():
        data = reference_preset()
        data["edges"] = edges
        presets[name] = Preset.model_validate(data)
    times, _ = alternating_rounds(renderer, presets, args.rounds)
    info = describe(renderer.ctx)
    print(f"renderer: {info.get('renderer')} | {info.get('version')}")
    base = statistics.median(times["none"])
    print(f"{'method':22} {'median ms':>10} {'x no edges':>11}  goal")
    for name, values in times.items():
        median = statistics.median(values)
        goal = GOALS.get(name, 1.5)
        ratio = median / base
        verdict = "" if name == "none" else ("met" if ratio <= goal else "NOT met")
        print(f"{name:22} {median:10.1f} {ratio:11.2f}  {goal if name != 'none' else ''} {verdict}")


if __name__ == "__main__":
    main()
