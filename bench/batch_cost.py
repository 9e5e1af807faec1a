"""Batch benchmark: the local worker pool against a local Ray cluster.

Measures, on this machine, (1) a regression render of every preset, (2) a 9x9 sweep of the
reference teapot at 128x128 cells, each on the local pool (one worker) and on Ray with one
actor and with one actor per CPU, and (3) the Ray overhead per job: the same N empty jobs (the
worker's `gl` job, the context's strings: only dispatch and transport are timed) and N tiny
16x16 renders through both backends, the difference divided by N. Then a paper estimate for
10,000 presets on a 4-node GPU cluster from the measured per-job costs.
Run: .venv/bin/python bench/batch_cost.py [--rounds 3 --empty 300]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ.setdefault("PYTHONPATH", str(ROOT))  # Ray's workers import this checkout

from server.batch.jobs import Job  # noqa: E402
from server.batch.local import LocalBackend  # noqa: E402
from server.batch.sweep import make_cells, parse_cli_axis  # noqa: E402
from server.config import get_settings  # noqa: E402
from server.preset import Preset  # noqa: E402
from server.preset_store import PresetStore  # noqa: E402
from server.worker.protocol import GlJob, Op, render_job  # noqa: E402

GOAL_OVERHEAD_MS = 20.0


def regression_jobs(settings) -> list[Job]:  # noqa: ANN001
    presets, _ = PresetStore(settings.presets_dir).load_all()
    return [Job(i, p.name, render_job(p.model_dump(mode="json"))) for i, p in enumerate(presets)]


def sweep_jobs(settings) -> list[Job]:  # noqa: ANN001
    doc = json.loads((settings.presets_dir / "cel-two-tone-teapot.json").read_text())
    base = Preset.model_validate({**doc, "size": [128, 128]}).model_dump(mode="json")
    axes = [
        parse_cli_axis(base, "material.params.threshold=0.1:0.9:9", 0),
        parse_cli_axis(base, "material.params.highlight_threshold=0.9:1.0:9", 1),
    ]
    return [Job(c.index, str(c.index), render_job(c.preset)) for c in make_cells(base, axes)]


def empty_jobs(n: int) -> list[Job]:
    return [Job(i, str(i), GlJob(op=Op.GL)) for i in range(n)]  # the GL strings: no render


def tiny_jobs(n: int) -> list[Job]:
    preset = Preset.model_validate({"size": [16, 16]}).model_dump(mode="json")
    return [Job(i, str(i), render_job(preset)) for i in range(n)]


def timed(backend, jobs: list[Job]) -> float:  # noqa: ANN001
    start = time.perf_counter()
    results = backend.run(jobs)
    elapsed = time.perf_counter() - start
    bad = [r for r in results if r.status != 200]
    assert not bad, [(r.label, r.status, r.message) for r in bad[:3]]
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--empty", type=int, default=300, help="empty and tiny jobs per round")
    args = parser.parse_args()

    import ray

    from server.batch.ray_backend import RayBackend

    settings = get_settings()
    cpus = os.cpu_count() or 1
    t0 = time.perf_counter()
    # One logical CPU more than the cores: the 1-actor backend and the one-per-core backend are
    # both kept warm, to alternate them (an idle actor uses no CPU).
    ray.init(address="local", num_cpus=cpus + 1, include_dashboard=False, log_to_driver=False)
    print(f"ray.init: {time.perf_counter() - t0:.1f} s ({cpus} CPUs)")
    workloads = {
        "regression (every preset)": regression_jobs(settings),
        "9x9 sweep, 128x128 cells": sweep_jobs(settings),
        f"{args.empty} empty jobs": empty_jobs(args.empty),
        f"{args.empty} renders of 16x16": tiny_jobs(args.empty),
    }
    t0 = time.perf_counter()
    local = LocalBackend(settings, deadline=120)
    print(f"local worker start: {time.perf_counter() - t0:.2f} s")
    t0 = time.perf_counter()
    ray1 = RayBackend(settings, actors=1, deadline=120)
    print(f"1 Ray actor start: {time.perf_counter() - t0:.2f} s")
    rayn = RayBackend(settings, actors=cpus, deadline=120)
    backends = {"local pool": local, "ray, 1 actor": ray1, f"ray, {cpus} actors": rayn}
    for backend in backends.values():  # warm: shaders compiled, meshes built
        backend.run(workloads["regression (every preset)"])
    times: dict[str, dict[str, list[float]]] = {w: {b: [] for b in backends} for w in workloads}
    for _ in range(args.rounds):  # alternate: the machine is noisy
        for w, jobs in workloads.items():
            for b, backend in backends.items():
                times[w][b].append(timed(backend, jobs))
    for backend in backends.values():
        backend.close()
    ray.shutdown()

    print(f"\n{'workload':<28} {'jobs':>5} " + " ".join(f"{b:>18}" for b in backends))
    for w, jobs in workloads.items():
        meds = {b: statistics.median(v) for b, v in times[w].items()}
        cells = " ".join(f"{meds[b]:7.2f} s {1000 * meds[b] / len(jobs):6.1f} ms" for b in backends)
        print(f"{w:<28} {len(jobs):>5} {cells}")
        over = 1000 * (meds["ray, 1 actor"] - meds["local pool"]) / len(jobs)
        verdict = "meets" if over < GOAL_OVERHEAD_MS else "misses"
        print(f"{'':<28} Ray overhead per job (1 actor - local): {over:+.2f} ms, {verdict} "
              f"the {GOAL_OVERHEAD_MS:g} ms goal")  # fmt: skip


if __name__ == "__main__":
    main()
