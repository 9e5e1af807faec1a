"""What the vector export (SVG, PDF of the visible edges) costs against edge count, beside one
4x-MSAA render of the teapot preset.

Cases: the gooch-illustration-teapot preset's view and edge settings on the cube, the teapot at
its own detail, the part, and the teapot at details 24 and 48 (about 55 k and 221 k edges);
``--large`` adds an icosphere of 491,520 edges (written as an OBJ to a temporary meshes folder)
to measure near the edge limit. In one process (no server), after a warm-up that loads every
mesh and builds its edge table (both cached in the worker too); rounds alternate the cases so a
noisy machine slows all alike. Each export is the worker's whole job: the scene pass without
MSAA for the depth, classification, visibility, chaining, and writing the SVG (or PDF). The
cold figure of each case is the first export of a fresh worker's mesh: loading it, its edge
table and its GPU buffers included. Goals: the teapot preset's SVG under one 4x-MSAA render of
it, and time growing linearly in edges. Then, for every explicit-edges preset, its path counts
and how well its SVG (rasterised by resvg) overlaps the GPU's explicit-edges layer: the
intersection over union of the ink masks, as they are and dilated by one pixel (the test's
figure, tests/test_vector_export.py).
Run: .venv/bin/python bench/vector_export.py [--rounds N] [--large]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server.preset import Preset  # noqa: E402

TEAPOT = json.loads((ROOT / "presets" / "gooch-illustration-teapot.json").read_text())


def case(source: str, detail: int | None) -> Preset:
    data = json.loads(json.dumps(TEAPOT))
    data["scene"]["mesh"]["source"] = source
    data["scene"]["mesh"]["detail"] = detail
    data["scene"]["mesh"]["normals"] = (
        "flat" if source in ("builtin:cube", "builtin:part") else ("smooth")
    )
    return Preset.model_validate(data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--large", action="store_true", help="add a 491,520-edge icosphere")
    args = parser.parse_args()

    from server.pipeline import build_graph
    from server.render.gl_context import create_context, describe
    from server.render.renderer import Renderer
    from server.render.vector import write_pdf, write_svg
    from server.worker.vector_job import make_drawing

    meshes = Path(tempfile.mkdtemp(prefix="toonlab-bench-"))
    cases = {
        "cube": case("builtin:cube", None),
        "teapot (preset)": Preset.model_validate(TEAPOT),
        "part": case("builtin:part", None),
        "teapot d24": case("builtin:teapot", 24),
        "teapot d48": case("builtin:teapot", 48),
    }
    if args.large:
        import trimesh

        trimesh.creation.icosphere(subdivisions=7).export(meshes / "ico7.obj")
        cases["icosphere 7"] = case("file:ico7.obj", None)

    ctx = create_context()
    renderer = Renderer(ctx, ROOT / "shaders", meshes, meshes / "uploads", planner=build_graph)
    print(f"renderer: {describe(ctx).get('renderer')}")

    cold: dict[str, float] = {}
    for name, preset in cases.items():
        start = time.perf_counter()
        write_svg(make_drawing(renderer, preset))
        cold[name] = (time.perf_counter() - start) * 1000.0
    teapot = cases["teapot (preset)"]
    renderer.render(teapot)  # warm the full frame's programs and targets

    wall: dict[str, list[float]] = {name: [] for name in [*cases, "pdf", "render 4x"]}
    parts: dict[str, dict[str, list[float]]] = {name: {} for name in cases}
    stats: dict[str, dict[str, float]] = {}
    for _ in range(args.rounds):
        start = time.perf_counter()
        renderer.render(teapot)
        wall["render 4x"].append((time.perf_counter() - start) * 1000.0)
        for name, preset in cases.items():
            start = time.perf_counter()
            drawing = make_drawing(renderer, preset)
            written = time.perf_counter()
            write_svg(drawing)
            done = time.perf_counter()
            wall[name].append((done - start) * 1000.0)
            drawing.stats["write_ms"] = (done - written) * 1000.0
            for key, value in drawing.stats.items():
                if key.endswith("_ms"):
                    parts[name].setdefault(key, []).append(value)
            stats[name] = drawing.stats
        start = time.perf_counter()
        write_pdf(make_drawing(renderer, teapot))
        wall["pdf"].append((time.perf_counter() - start) * 1000.0)

    med = {name: statistics.median(v) for name, v in wall.items()}
    print(
        f"\n{'case':16} {'edges':>8} {'drawn':>6} {'samples':>8} {'paths':>5} {'cold ms':>8} "
        f"{'SVG ms':>7}  {'depth':>6} {'class':>6} {'visib':>6} {'chain':>6} {'write':>6}"
    )
    for name in cases:
        s = stats[name]
        p = {k: statistics.median(v) for k, v in parts[name].items()}
        print(
            f"{name:16} {int(s['edges']):8d} {int(s['drawn_edges']):6d} {int(s['samples']):8d} "
            f"{int(s['paths']):5d} {cold[name]:8.0f} {med[name]:7.1f}  {p['depth_ms']:6.1f} "
            f"{p['classify_ms']:6.1f} {p['visibility_ms']:6.1f} {p['chain_ms']:6.1f} "
            f"{p['write_ms']:6.1f}"
        )
    render = med["render 4x"]
    ratio = med["teapot (preset)"] / render
    print(f"\nteapot preset, one 4x-MSAA render (final frame, readback): {render:.1f} ms")
    print(
        f"teapot preset SVG: {med['teapot (preset)']:.1f} ms = {ratio:.2f}x the render "
        f"(goal < 1: {'met' if ratio < 1 else 'NOT met'}); PDF {med['pdf']:.1f} ms"
    )
    # Linear growth: the time above the smallest case, per 1,000 edges, for the big teapots.
    base_edges, base_ms = stats["cube"]["edges"], med["cube"]
    print("\ngrowth (time above the cube's, per 1,000 edges):")
    for name in ("teapot d24", "teapot d48", *(["icosphere 7"] if args.large else [])):
        extra = (med[name] - base_ms) / ((stats[name]["edges"] - base_edges) / 1000.0)
        print(f"  {name:14} {extra:6.2f} ms per 1k edges")
    fidelity(renderer)


def fidelity(renderer) -> None:  # noqa: ANN001
    from tests.test_vector_export import EXPLICIT_PRESETS, dilate, ink_masks

    print(f"\n{'preset':28} {'IoU':>6} {'dilated':>8}  paths per group")
    for name in EXPLICIT_PRESETS:
        preset = Preset.model_validate_json((ROOT / "presets" / f"{name}.json").read_text())
        vector, gpu = ink_masks(renderer, preset)
        plain = (vector & gpu).sum() / (vector | gpu).sum()
        a, b = dilate(vector), dilate(gpu)
        counts = make_drawing_counts(renderer, preset)
        print(f"{name:28} {plain:6.3f} {(a & b).sum() / (a | b).sum():8.3f}  {counts}")


def make_drawing_counts(renderer, preset: Preset) -> str:  # noqa: ANN001
    from server.worker.vector_job import make_drawing

    counts = make_drawing(renderer, preset).counts()
    return ", ".join(f"{k} {n}" for k, n in counts.items() if n)


if __name__ == "__main__":
    main()
