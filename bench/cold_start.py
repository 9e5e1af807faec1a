"""Cold start: ``toonlab serve`` launched → the default preset's first frame received.

End to end (``--rounds`` launches, alternating with the phases below): the time from starting
the server process to `/healthz` answering, and to the first ``POST /api/render`` of the
default preset (the file in presets/, as the page asks for it) answering its PNG; the worker's
``X-Render-Ms`` of that frame, and of a second one (compiled, uploaded: what the first paid
for is the difference).

Phases, each in a fresh Python process (wall and CPU ms, as a worker pays them one after the
other): importing the web side (``server.api.app``), importing the worker side
(``server.worker.process``), making the EGL context, the render core on it, the default
preset's first frame split into the mesh (built or read from the mesh disk cache) and the rest
(programs compiled, targets made, the frame drawn and read back), and a second frame.
Then the footprint: every process of the server, PSS, a few seconds after the second frame
(the spare made by then).

The start's own timeline (``TOONLAB_START_MARKS``, server/start_marks.py): when each process
reached each mark (ms after the launch) and the CPU it had used by then, and each process's
CPU time when the first frame arrived (/proc). Under load the wall times stretch; the CPU
times hold. ``--root DIR`` launches another checkout (a copy of main, to compare before and
after in the same minutes; one without the marks gives the rest).
Run: .venv/bin/python bench/cold_start.py [--rounds 5] [--root DIR] [--compare DIR] [--no-phases]
"""

from __future__ import annotations

import argparse
import compileall
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.processes import cpu_ms, memory, roles  # noqa: E402
from server.devserver import child_env, free_port  # noqa: E402
from server.start_marks import ENV as MARKS_ENV  # noqa: E402

SETTLE_S = 4.0  # after the second frame, before the footprint is read

DEFAULT = ROOT / "presets" / "cel-two-tone-teapot.json"

# The phases as one worker pays them, timed inside a fresh interpreter (printed as JSON).
PHASES = r"""
import json, sys, time
from pathlib import Path
sys.path.insert(0, sys.argv[1])
out = {}
def mark(name, t0, c0):
    out[name] = [(time.perf_counter() - t0) * 1000, (time.process_time() - c0) * 1000]
    return time.perf_counter(), time.process_time()
t, c = time.perf_counter(), time.process_time()
import server.api.app  # noqa: F401  (the web process's imports, for comparison)
t, c = mark("web imports", t, c)
import server.worker.process as process
t, c = mark("worker imports", t, c)
from server.config import get_settings
from server.preset import Preset
from server.render.gl_context import create_context
from server.worker.protocol import WorkerConfig
config = WorkerConfig.from_settings(get_settings())
ctx = create_context(config.egl_device, config.llvmpipe_threads)
t, c = mark("EGL context", t, c)
from server.render.meshes import disk_cache
from server.render.renderer import Renderer
from server.pipeline import build_graph
disk_cache.configure(Path(config.cache_dir, "meshes"))
renderer = Renderer(ctx, Path(config.shaders_dir), Path(config.meshes_dir),
                    Path(config.uploads_dir), config.max_triangles, Path(config.textures_dir),
                    planner=build_graph, target_cache_bytes=config.target_cache_bytes)
t, c = mark("render core", t, c)
preset = Preset.model_validate(json.loads(Path(sys.argv[2]).read_text()))
renderer.mesh(preset.scene.mesh.source, preset.scene.mesh.detail)
t, c = mark("first mesh", t, c)
frame = renderer.render(preset)
process.encode_frame(frame.pixels)
t, c = mark("first frame (compile, targets, draw, PNG)", t, c)
frame = renderer.render(preset)
process.encode_frame(frame.pixels)
t, c = mark("second frame", t, c)
print(json.dumps(out))
"""


def phases() -> dict[str, list[float]]:
    done = subprocess.run(
        [sys.executable, "-c", PHASES, str(ROOT), str(DEFAULT)],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def end_to_end(
    tmp: Path, footprint: dict[str, float], root: Path, timeline: dict[str, float]
) -> dict[str, float]:
    """Launch the server (of checkout ``root``), wait for /healthz, ask for the default
    preset's frame. ``timeline``: each mark's ms after the launch and its process's CPU ms, and
    each process's CPU ms at the first frame."""
    port = free_port()
    body = DEFAULT.read_bytes()
    url = f"http://127.0.0.1:{port}"
    marks = tmp / "marks.txt"
    marks.unlink(missing_ok=True)
    env = child_env({MARKS_ENV: str(marks)}, root)
    launched = time.time()
    start = time.perf_counter()
    with (tmp / "server.log").open("ab") as log:
        server = subprocess.Popen(
            [sys.executable, "-m", "server.cli", "serve", "--port", str(port)],
            cwd=root,
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
    try:
        with httpx.Client(base_url=url, timeout=60) as client:
            while True:
                try:
                    if client.get("/healthz").status_code == 200:
                        break
                except httpx.TransportError:
                    time.sleep(0.01)
            healthy = time.perf_counter()
            reply = client.post(
                "/api/render", content=body, headers={"content-type": "application/json"}
            )
            reply.raise_for_status()
            first = time.perf_counter()
            first_wall = time.time()
            active = client.get("/healthz").json()["worker_pid"]
            for role, pid in roles(server.pid, active).items():
                try:
                    timeline[f"CPU at the first frame: {role}"] = cpu_ms(pid)
                except OSError:
                    continue
            for line in marks.read_text().splitlines() if marks.exists() else ():
                wall, cpu, _pid, label = line.split(" ", 3)
                if float(wall) <= first_wall:
                    timeline[f"{label} (ms, CPU ms)"] = (float(wall) - launched) * 1000
                    timeline[f"{label} CPU"] = float(cpu)
            second = client.post(
                "/api/render", content=body, headers={"content-type": "application/json"}
            )
            second.raise_for_status()
            # Footprint after start: the spare is made once the first frame is answered; give
            # it time to start, then add up every process of the server (PSS: shared pages
            # split among the processes that map them, so the sum is what the server costs).
            time.sleep(SETTLE_S)
            active = client.get("/healthz").json()["worker_pid"]
            named = roles(server.pid, active)
            for role, pid in named.items():
                footprint[role] = memory(pid).pss
        return {
            "healthz": (healthy - start) * 1000,
            "first frame": (first - start) * 1000,
            "first frame after healthz": (first - healthy) * 1000,
            "its X-Render-Ms": float(reply.headers["x-render-ms"]),
            "second X-Render-Ms": float(second.headers["x-render-ms"]),
        }
    finally:
        server.terminate()
        server.wait(timeout=30)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--root", type=Path, default=ROOT, help="the checkout to launch")
    parser.add_argument(
        "--compare", type=Path, help="another checkout, launched after each launch of --root"
    )
    parser.add_argument("--no-phases", action="store_true", help="only the launches")
    args = parser.parse_args()
    roots = [args.root.resolve(), *([args.compare.resolve()] if args.compare else [])]
    runs = {root: Run() for root in roots}
    phase: dict[str, list[list[float]]] = {}
    # Bytecode as an installed server has it from its second start on: with
    # PYTHONDONTWRITEBYTECODE set (as on the shared build machine) every launch would compile
    # the project's ~150 modules from source again, ~50 ms of the web process's CPU and ~100 ms
    # of the fork server's.
    for root in roots:
        compileall.compile_dir(root / "server", quiet=1)
    with tempfile.TemporaryDirectory() as tmp:
        for root in roots:  # once first: the mesh disk cache, the file cache
            end_to_end(Path(tmp), {}, root, {})
        for round_no in range(1, args.rounds + 1):
            # Alternating, so that a busy moment slows both alike.
            for root, run in runs.items():
                run.launch(Path(tmp), root)
            for k, v in ({} if args.no_phases else phases()).items():
                phase.setdefault(k, []).append(v)
            firsts = ", ".join(f"{run.e2e['first frame'][-1]:.0f}" for run in runs.values())
            print(f"round {round_no}: first frame {firsts} ms", flush=True)
    for root, run in runs.items():
        run.report(f"{root}", args.rounds)
    if len(roots) == 2:
        a, b = (runs[root].e2e["first frame"] for root in roots)
        ratios = sorted(x / y for x, y in zip(a, b, strict=True))
        print(
            f"\nfirst frame, {roots[0].name} ÷ {roots[1].name} per round: median "
            f"{statistics.median(ratios):.2f} ({ratios[0]:.2f}–{ratios[-1]:.2f})"
        )
    if phase:
        print("\nphases in a fresh process (median wall ms, CPU ms):")
        for k, v in phase.items():
            wall = statistics.median(x[0] for x in v)
            cpu = statistics.median(x[1] for x in v)
            print(f"  {k:44} {wall:7.0f} {cpu:7.0f}")
    print(f"load average: {os.getloadavg()[0]:.1f}")


class Run:
    """One checkout's launches: the end-to-end figures, the timeline, the footprint."""

    def __init__(self) -> None:
        self.e2e: dict[str, list[float]] = {}
        self.lines: dict[str, list[float]] = {}
        self.pss: dict[str, list[float]] = {}

    def launch(self, tmp: Path, root: Path) -> None:
        footprint: dict[str, float] = {}
        timeline: dict[str, float] = {}
        for k, v in end_to_end(tmp, footprint, root, timeline).items():
            self.e2e.setdefault(k, []).append(v)
        for k, v in timeline.items():
            self.lines.setdefault(k, []).append(v)
        for k, v in footprint.items():
            self.pss.setdefault(k, []).append(v)
        self.pss.setdefault("total", []).append(sum(footprint.values()))

    def report(self, name: str, rounds: int) -> None:
        e2e, lines, pss = self.e2e, self.lines, self.pss
        print(f"\n== {name}")
        print(f"launch → default preset's first frame ({rounds} launches, median, range):")
        for k, v in e2e.items():
            print(f"  {k:28} {statistics.median(v):7.0f} ms  ({min(v):.0f}–{max(v):.0f})")
        print("the start's timeline (ms after the launch, its process's CPU ms; median):")
        marks = (k for k in lines if k.endswith("(ms, CPU ms)"))
        for k in sorted(marks, key=lambda k: statistics.median(lines[k])):
            cpu = statistics.median(lines[k.replace("(ms, CPU ms)", "CPU")])
            print(f"  {k[:-13]:52} {statistics.median(lines[k]):7.0f} {cpu:7.0f}")
        for k, v in lines.items():
            if k.startswith("CPU at"):
                print(f"  {k:52} {statistics.median(v):7.0f} CPU ms  ({min(v):.0f}–{max(v):.0f})")
        print(f"footprint {SETTLE_S:.0f} s after the second frame (PSS MiB, median, range):")
        for k, v in pss.items():
            print(f"  {k:28} {statistics.median(v):7.1f}  ({min(v):.1f}–{max(v):.1f})")


if __name__ == "__main__":
    main()
