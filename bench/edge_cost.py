"""What each inking method costs: the reference scene (bench/reference.py: two-tone cel, 512x512,
4x MSAA, teapot at detail 32) with one edge entry, against the same frame with no edges.

In one process (render + readback, no PNG, no server), after a warm-up that builds every
program and buffer. Rounds alternate between the methods so that a noisy machine slows all of
them alike; the figures are the median frame time (wall and process CPU) of each, and the median
of its per-round ratios to the no-edge frame.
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
# The goals: Sobel within 1.6x of the frame, every other method 1.4x.
GOALS = {"sobel": 1.6}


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
    times, cpu = alternating_rounds(renderer, presets, args.rounds)
    info = describe(renderer.ctx)
    print(f"renderer: {info.get('renderer')} | {info.get('version')}")
    # Ratios are the median over rounds of each round's method / no-edge frame (the two ran
    # moments apart, so a loaded machine's slow spells cancel); process CPU time (llvmpipe's
    # threads are this process's) counts the work done, which the load disturbs less than the
    # wall clock.
    print(f"{'method':22} {'median ms':>10} {'x no edges':>11} {'CPU ms':>8} {'x CPU':>6}  goal")
    for name, values in times.items():
        ratio = statistics.median(v / b for v, b in zip(values, times["none"], strict=True))
        ratio_cpu = statistics.median(v / b for v, b in zip(cpu[name], cpu["none"], strict=True))
        goal = GOALS.get(name, 1.4)
        verdict = "" if name == "none" else ("met" if ratio <= goal else "NOT met")
        print(
            f"{name:22} {statistics.median(values):10.1f} {ratio:11.2f} "
            f"{statistics.median(cpu[name]):8.1f} {ratio_cpu:6.2f}"
            f"  {goal if name != 'none' else ''} {verdict}"
        )


if __name__ == "__main__":
    main()
