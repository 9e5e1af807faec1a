"""What hatching costs: the reference scene (bench/reference.py: the teapot at detail
32, 4x MSAA) shaded by hatching (blend and threshold modes) against the same frame in two-tone
cel, at 512x512 and 1536x1536 (the dominant plane; the three planes blended once; the mesh's
UVs once, ``--mesh builtin:sphere`` for a mesh that has them); and the tonal art map's build
time.

In one process (render + readback, no PNG, no server), after a warm-up that builds every
program, buffer and TAM. Rounds alternate between the cases so that a noisy machine slows all
of them alike; the figures are the median frame time (wall and process CPU) of each and the
median of its per-round ratios to the cel frame of the same size. The TAM build is timed
without its cache (build_tam), a few times, median.
Run: .venv/bin/python bench/hatching_cost.py [--rounds N] [--builds N] [--mesh SOURCE]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.reference import (  # noqa: E402
    alternating_rounds,
    in_process_renderer,
    reference_preset,
)
from server.preset import Preset  # noqa: E402

MATERIALS: dict[str, dict] = {
    "cel": {"technique": "cel"},
    "hatching (blend)": {"technique": "hatching", "params": {"mode": "blend"}},
    "hatching (threshold)": {"technique": "hatching", "params": {"mode": "threshold"}},
    "hatching (blend, 3 planes)": {
        "technique": "hatching",
        "params": {"mode": "blend", "projection": "blend"},
    },
    # The mesh's UVs (the teapot has none: the dominant plane, through the UV path's shader).
    "hatching (blend, uv)": {
        "technique": "hatching",
        "params": {"mode": "blend", "projection": "uv"},
    },
}
GOAL = 1.5  # the hatched frame within 1.5x the cel frame at 512x512


def tam_build_ms(builds: int) -> tuple[float, float, int]:
    """Median wall and CPU ms of building the default TAM, and its bytes on the GPU."""
    from server.techniques.materials.hatching import HatchingParams, layer_count, tam_spec
    from server.techniques.materials.hatching_tam import build_tam

    spec = tam_spec(HatchingParams())
    wall, cpu = [], []
    for _ in range(builds):
        start, start_cpu = time.perf_counter(), time.process_time()
        tam = build_tam(spec)
        wall.append((time.perf_counter() - start) * 1000.0)
        cpu.append((time.process_time() - start_cpu) * 1000.0)
    # The RGBA array (two layers for six tones) and the R8 threshold, all levels, as uploaded.
    texels = sum(t.shape[1] * t.shape[2] for t in tam.ink)
    return (
        statistics.median(wall),
        statistics.median(cpu),
        texels * (4 * layer_count(spec.tones) + 1),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--builds", type=int, default=3)
    parser.add_argument(
        "--mesh", default=None, help="another mesh source for the scene, e.g. builtin:sphere"
    )
    args = parser.parse_args()

    from server.render.gl_context import describe

    wall, cpu, size = tam_build_ms(args.builds)
    print(
        f"TAM build (default: 6 tones, 256² to 32², 4 levels): {wall:.0f} ms wall, "
        f"{cpu:.0f} ms CPU; {size / 1024:.0f} KiB of textures"
    )
    renderer = in_process_renderer()
    info = describe(renderer.ctx)
    print(f"renderer: {info.get('renderer')} | {info.get('version')}")
    for side in (512, 1536):
        presets = {}
        for name, material in MATERIALS.items():
            data = reference_preset()
            data["size"] = [side, side]
            data["material"] = material
            if args.mesh:
                data["scene"]["mesh"] = {"source": args.mesh, "detail": 64}
            presets[name] = Preset.model_validate(data)
        times, cpu_ms = alternating_rounds(renderer, presets, args.rounds)
        print(f"\n{side}x{side}")
        print(f"{'material':26} {'median ms':>10} {'x cel':>6} {'CPU ms':>8} {'x CPU':>6}  goal")
        for name, values in times.items():
            ratio = statistics.median(v / b for v, b in zip(values, times["cel"], strict=True))
            ratio_cpu = statistics.median(
                v / b for v, b in zip(cpu_ms[name], cpu_ms["cel"], strict=True)
            )
            verdict = ""
            if side == 512 and name != "cel":
                verdict = f"{GOAL} {'met' if ratio <= GOAL else 'NOT met'}"
            print(
                f"{name:26} {statistics.median(values):10.1f} {ratio:6.2f} "
                f"{statistics.median(cpu_ms[name]):8.1f} {ratio_cpu:6.2f}  {verdict}"
            )


if __name__ == "__main__":
    main()
