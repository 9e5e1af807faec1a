"""Edge methods and a post effect through the REST API: POST /api/render of the torus scene
scene (bench/render_latency.py's: two-tone cel, the torus at detail 128, 512², 1 sample) with
one edge entry or one post entry, against the plain frame, through a running `toonlab serve`,
PNG included. Requests alternate between the cases, one at a time; the ratios are the medians
of each round's ratio to the plain frame.
Run: .venv/bin/python bench/rest_edges.py [--rounds 15 --runs 8]
"""

from __future__ import annotations

import argparse
import copy
import statistics
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.render_latency import scene  # noqa: E402
from server.devserver import dev_server  # noqa: E402

CASES: dict[str, dict] = {
    "plain": {},
    "sobel": {"edges": [{"technique": "sobel"}]},
    "shell": {"edges": [{"technique": "shell"}]},
    "surface_angle": {"edges": [{"technique": "surface_angle"}]},
    "sepia": {"post": [{"technique": "sepia"}]},
}
GOALS = {"sobel": 1.6}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--runs", type=int, default=8, help="requests per case per round")
    args = parser.parse_args()
    bodies = {}
    for name, extra in CASES.items():
        body = copy.deepcopy(scene("torus", None))
        body.update(extra)
        bodies[name] = body
    times: dict[str, list[float]] = {k: [] for k in CASES}
    with (
        tempfile.TemporaryDirectory() as tmp,
        dev_server({}, Path(tmp) / "server.log") as dev,
        httpx.Client(base_url=dev.url, timeout=30) as client,
    ):
        for body in bodies.values():
            for _ in range(3):
                client.post("/api/render", json=body).raise_for_status()
        for _ in range(args.rounds):
            for name, body in bodies.items():
                one = []
                for _ in range(args.runs):
                    start = time.perf_counter()
                    client.post("/api/render", json=body).raise_for_status()
                    one.append((time.perf_counter() - start) * 1000)
                times[name].append(statistics.median(one))
    print("the torus scene, 512², 1 sample, through POST /api/render (PNG included)")
    print(f"{'case':16} {'median ms':>10} {'x plain':>8}  goal")
    for name, values in times.items():
        ratio = statistics.median(v / p for v, p in zip(values, times["plain"], strict=True))
        goal = GOALS.get(name, 1.4) if name in ("sobel", "shell", "surface_angle") else None
        verdict = "" if goal is None else ("met" if ratio <= goal else "NOT met")
        print(f"{name:16} {statistics.median(values):10.1f} {ratio:8.2f}  {goal or ''} {verdict}")


if __name__ == "__main__":
    main()
