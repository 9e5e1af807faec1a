"""The reference scene both benchmarks measure: the default preset (two-tone cel,
cel-two-tone-teapot, 512x512, 4x MSAA) with the teapot at detail 32: 65,280 triangles."""

from __future__ import annotations

import json
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
NAME = "bench-reference"


def reference_preset(samples: int | None = None) -> dict:
    data = json.loads((REPO / "presets" / "cel-two-tone-teapot.json").read_text())
    data["name"] = NAME
    data["description"] = "benchmark reference: two-tone cel, 512x512, teapot detail 32"
    data["size"] = [512, 512]
    data["scene"]["mesh"]["detail"] = 32
    if samples is not None:
        data["samples"] = samples
    return data


def in_process_renderer(  # noqa: ANN201  (a Renderer; GL is imported only when called)
    meshes_dir: Path | None = None, max_triangles: int = 2_000_000
):
    """A render core on this process's own EGL context, as the worker builds it."""
    from server.pipeline import build_graph
    from server.render import malloc_tuning
    from server.render.gl_context import create_context
    from server.render.renderer import Renderer

    malloc_tuning.tune()  # as the worker does (server/worker/process.py worker_main)
    ctx = create_context()
    meshes = meshes_dir or REPO / "meshes"
    uploads = meshes_dir or REPO / "var" / "uploads"
    return Renderer(ctx, REPO / "shaders", meshes, uploads, max_triangles, planner=build_graph)


def alternating_rounds(renderer, cases: dict, rounds: int) -> tuple[dict, dict]:  # noqa: ANN001
    """Warm every case up once (compile, upload, build targets), then render them in turn,
    ``rounds`` times, so a noisy machine slows all alike. A case is a preset, or (preset,
    targets to keep: e.g. every step of a post chain, which keeps it unfused). Returns (wall ms,
    process CPU ms) lists per case name."""
    import time

    cases = {k: v if isinstance(v, tuple) else (v, ()) for k, v in cases.items()}
    for preset, keep in cases.values():
        renderer.render(preset, keep=keep)
    wall: dict[str, list[float]] = {name: [] for name in cases}
    cpu: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(rounds):
        for name, (preset, keep) in cases.items():
            start, start_cpu = time.perf_counter(), time.process_time()
            renderer.render(preset, keep=keep)
            wall[name].append((time.perf_counter() - start) * 1000.0)
            cpu[name].append((time.process_time() - start_cpu) * 1000.0)
    return wall, cpu
