"""Foundation benchmark: the in-process floor against POST /api/render through the server.

Reference scene (bench/reference.py): the default preset, two-tone cel at 512x512 with 4x MSAA,
the Utah teapot at detail 32 (65,280 triangles); --samples 1 measures it without MSAA.
Prints the floor (render + readback + PNG encode in one process, no server), the median
latency of POST /api/render through a running `toonlab serve`, their ratio, the peak memory
(VmHWM) of the server and its worker processes, and the PNG encoder's speed against size at
each zlib level. Run: .venv/bin/python bench/render_latency.py [--runs N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.reference import reference_preset  # noqa: E402
from server.devserver import dev_server  # noqa: E402
from server.pipeline import build_graph  # noqa: E402
from server.preset import Preset  # noqa: E402

REFERENCE: dict = reference_preset()


def floor(runs: int) -> tuple[list[float], int, bytes]:
    from server.render.gl_context import create_context
    from server.render.png import encode_png
    from server.render.renderer import Renderer

    ctx = create_context()
    renderer = Renderer(
        ctx, ROOT / "shaders", ROOT / "meshes", ROOT / "var" / "uploads", planner=build_graph
    )
    preset = Preset.model_validate(REFERENCE)
    mesh = renderer.mesh(preset.scene.mesh.source, preset.scene.mesh.detail)
    png = b""
    for _ in range(3):  # warm: compile, upload, allocate
        png = encode_png(renderer.render(preset).pixels)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        png = encode_png(renderer.render(preset).pixels)
        times.append((time.perf_counter() - start) * 1000)
    return times, mesh.triangle_count, png


def encoder_table(png: bytes) -> list[tuple[int, float, int]]:
    from server.render.png import decode_png, encode_png

    pixels = decode_png(png)
    rows = []
    for level in (0, 1, 3, 6, 9):
        times = []
        for _ in range(10):
            start = time.perf_counter()
            data = encode_png(pixels, level)
            times.append((time.perf_counter() - start) * 1000)
        rows.append((level, statistics.median(times), len(data)))
    return rows


def peak_kib(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
    return 0


def children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


def through_server(runs: int, parts: dict[str, list[float]]) -> tuple[list[float], dict[str, int]]:
    with (
        tempfile.TemporaryDirectory() as tmp,
        dev_server({}, Path(tmp) / "server.log") as dev,
        httpx.Client(base_url=dev.url, timeout=30) as client,
    ):
        for _ in range(3):
            client.post("/api/render", json=REFERENCE).raise_for_status()
        times = []
        for _ in range(runs):
            start = time.perf_counter()
            reply = client.post("/api/render", json=REFERENCE)
            reply.raise_for_status()
            times.append((time.perf_counter() - start) * 1000)
            for key in ("x-render-ms", "x-encode-ms", "x-roundtrip-ms"):
                parts.setdefault(key, []).append(float(reply.headers[key]))
        memory = {"server": peak_kib(dev.process.pid)}
        for i, child in enumerate(children(dev.process.pid)):
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
            role = "resource tracker" if b"resource_tracker" in cmdline else "render worker"
            memory[f"{role} #{i}"] = peak_kib(child)
        return times, memory


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=40, help="requests per round")
    parser.add_argument(
        "--rounds",
        type=int,
        default=3,
        help="floor and server measured alternately, this many times",
    )
    parser.add_argument("--samples", type=int, choices=(1, 2, 4, 8), help="override MSAA")
    args = parser.parse_args()
    if args.samples:
        REFERENCE["samples"] = args.samples
    floor_ms: list[float] = []
    server_ms: list[float] = []
    parts: dict[str, list[float]] = {}
    # This machine is noisy (2 shared cores): alternate the two so that both see the same
    # background, and report each round's ratio beside the pooled one.
    for round_no in range(1, args.rounds + 1):
        f, triangles, png = floor(args.runs)
        srv, memory = through_server(args.runs, parts)
        floor_ms += f
        server_ms += srv
        print(
            f"round {round_no}: floor {statistics.median(f):.1f} ms, server "
            f"{statistics.median(srv):.1f} ms, ratio "
            f"{statistics.median(srv) / statistics.median(f):.2f}x"
        )
    f_med, s_med = statistics.median(floor_ms), statistics.median(server_ms)
    p95 = lambda xs: sorted(xs)[int(0.95 * (len(xs) - 1))]  # noqa: E731
    print(
        f"reference scene: two-tone cel, 512x512, {REFERENCE['samples']}x MSAA, teapot "
        f"{triangles} triangles, "
        f"{args.runs} requests x {args.rounds} rounds each"
    )
    print(f"in-process floor (render+readback+PNG): median {f_med:.1f} ms, p95 {p95(floor_ms):.1f}")
    print(
        f"POST /api/render via server:            median {s_med:.1f} ms, p95 {p95(server_ms):.1f}"
    )
    print(f"ratio server/floor: {s_med / f_med:.2f}x  (target <= 1.3x)")
    med = {k: statistics.median(v) for k, v in parts.items()}
    print(
        f"  of which: worker render {med['x-render-ms']:.1f} + encode {med['x-encode-ms']:.1f} ms; "
        f"worker round trip (pipe, thread hop) "
        f"{med['x-roundtrip-ms'] - med['x-render-ms'] - med['x-encode-ms']:.1f} ms; "
        f"HTTP, routing, validation {s_med - med['x-roundtrip-ms']:.1f} ms"
    )
    print("peak memory (VmHWM): " + ", ".join(f"{k} {v / 1024:.0f} MiB" for k, v in memory.items()))
    print("PNG encoder (Pillow zlib) on the reference frame:")
    for level, ms, size in encoder_table(png):
        print(f"  level {level}: {ms:6.2f} ms  {size / 1024:7.1f} KiB")
    print(json.dumps({"floor_ms": f_med, "server_ms": s_med, "ratio": s_med / f_med}))


if __name__ == "__main__":
    main()
