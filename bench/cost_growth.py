"""How a frame's cost grows: render time against output pixels (128² … 2048², the reference
teapot of 65,280 triangles) and against triangles (a torus of 1 k … 1 M triangles at 512²),
for the plain frame, one edge method (shell) and one post chain (contrast → grayscale → sepia,
fused), printing each curve and its slope on log-log axes (1.0: linear; below: a fixed cost
still shows; above: worse than linear).

In one process (render + readback, no PNG), after a warm-up; rounds alternate between the
cases (bench/reference.py). Wall time and the process's CPU time (llvmpipe's threads
included), each the median of the rounds.
Run: .venv/bin/python bench/cost_growth.py [--rounds 3] [--samples 4]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.reference import (  # noqa: E402
    alternating_rounds,
    in_process_renderer,
    reference_preset,
)
from server.preset import Preset  # noqa: E402

SIZES = (128, 256, 512, 1024, 1536, 2048)
TRIANGLES = (1_000, 4_000, 16_000, 65_000, 262_000, 1_000_000)
VARIANTS = {
    "plain": {},
    "shell": {"edges": [{"technique": "shell"}]},
    "post chain": {
        "post": [{"technique": "contrast"}, {"technique": "grayscale"}, {"technique": "sepia"}]
    },
}


def torus_file(folder: Path, triangles: int) -> str:
    """A torus of about ``triangles`` triangles, as a PLY in ``folder``; its file: source."""
    import numpy as np
    import trimesh

    n = max(4, int(math.sqrt(triangles / 2)))
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, n, endpoint=False),
                       np.linspace(0, 2 * np.pi, n, endpoint=False), indexing="ij")  # fmt: skip
    r, a = 1.0, 0.4
    pts = np.stack(
        [(r + a * np.cos(v)) * np.cos(u), a * np.sin(v), (r + a * np.cos(v)) * np.sin(u)], -1
    )
    idx = np.arange(n * n).reshape(n, n)
    i0, i1 = idx, np.roll(idx, -1, axis=0)
    i2, i3 = np.roll(idx, -1, axis=1), np.roll(np.roll(idx, -1, axis=0), -1, axis=1)
    faces = np.concatenate([np.stack([i0, i2, i1], -1), np.stack([i1, i2, i3], -1)]).reshape(-1, 3)
    name = f"torus-{len(faces)}.ply"
    trimesh.Trimesh(pts.reshape(-1, 3), faces, process=False).export(folder / name)
    return f"file:{name}"


def slopes(xs: list[float], ys: list[float]) -> list[float]:
    return [
        math.log(ys[i + 1] / ys[i]) / math.log(xs[i + 1] / xs[i])
        for i in range(len(xs) - 1)
        if ys[i] > 0 and ys[i + 1] > 0
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--samples", type=int, default=4)
    args = parser.parse_args()

    from server.render.gl_context import describe

    meshes = Path(tempfile.mkdtemp(prefix="toonlab-growth-"))
    renderer = in_process_renderer(meshes, max_triangles=4_000_000)
    info = describe(renderer.ctx)
    print(f"renderer: {info.get('renderer')} | {info.get('version')} | rounds {args.rounds}")

    def make(variant: str, size: int, source: str | None = None) -> Preset:
        data = {**reference_preset(args.samples), **VARIANTS[variant], "size": [size, size]}
        if source:
            data["scene"] = {**data["scene"], "mesh": {"source": source}}
        return Preset.model_validate(data)

    by_pixels = {(v, s): make(v, s) for v in VARIANTS for s in SIZES}
    sources = {t: torus_file(meshes, t) for t in TRIANGLES}
    by_triangles = {(v, t): make(v, 512, sources[t]) for v in VARIANTS for t in TRIANGLES}
    for title, cases, xs, unit in (
        ("output pixels (teapot, 65,280 triangles)", by_pixels, SIZES, "px²"),
        ("triangles (torus at 512²)", by_triangles, TRIANGLES, "tris"),
    ):
        named = {f"{v} {x}": p for (v, x), p in cases.items()}
        wall, cpu = alternating_rounds(renderer, named, args.rounds)
        for label, times in (("wall", wall), ("CPU", cpu)):
            print(f"\n=== {title}: {label} ms, {args.samples}x MSAA ===")
            print(f"{'':12}" + "".join(f"{x:>10}" for x in xs))
            for v in VARIANTS:
                ys = [statistics.median(times[f"{v} {x}"]) for x in xs]
                print(f"{v:12}" + "".join(f"{y:10.1f}" for y in ys))
                amount = [x * x if unit == "px²" else x for x in xs]
                print(
                    f"{'  slope':12}" + " " * 10 + "".join(f"{s:10.2f}" for s in slopes(amount, ys))
                )


if __name__ == "__main__":
    main()
