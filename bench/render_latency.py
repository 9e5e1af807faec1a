"""The in-process floor against POST /api/render through the server, and where the difference goes.

Scenes: ``torus`` (the default preset's two-tone cel on the built-in torus at detail
128, 65,536 triangles, 512x512, 1 sample) or ``teapot`` (bench/reference.py: the default preset
with the teapot at detail 32, 65,280 triangles, 4x MSAA unless --samples).

The floor is one process doing what a request needs: render + readback + PNG (the worker's encoder,
server/render/png.py: encode_frame).
The server is a running `toonlab serve` asked by one client, one request at a time. The two are
measured in alternating rounds (this machine is shared: both see the same background).

Printed: each round's medians and ratio; the pooled medians, p95 and ratio; the split of a
request (the worker's render and encode from its headers against the floor's own, the worker
round trip: pipe, pickling, the thread hop; HTTP, routing and validation with the client); CPU
time per frame of the floor against each server process and the client (what a loaded machine
cannot hide); each server process's memory after the run (PSS, PSS of anonymous memory, peak
RSS); the PNG encoder at each zlib level on the frame.
With --light-client, also the same requests from the standard library's http.client (a lighter
client than httpx), as extra information: the goal's figure stays httpx's.
Run: .venv/bin/python bench/render_latency.py [--scene torus|teapot] [--runs N --rounds R]
[--light-client]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.processes import cpu_ms, descendants, memory, roles  # noqa: E402
from bench.reference import in_process_renderer, reference_preset  # noqa: E402
from server.devserver import dev_server  # noqa: E402
from server.preset import Preset  # noqa: E402


def scene(name: str, samples: int | None) -> dict:
    if name == "teapot":
        return reference_preset(samples)
    data = reference_preset(samples or 1)
    data["description"] = "the torus scene: two-tone cel, the torus at detail 128, 512x512"
    data["scene"]["mesh"] = {**data["scene"]["mesh"], "source": "builtin:torus", "detail": 128}
    return data


def median(xs: list[float]) -> float:
    return statistics.median(xs)


def p95(xs: list[float]) -> float:
    return sorted(xs)[int(0.95 * (len(xs) - 1))]


def floor_frame(renderer, preset: Preset, parts: dict[str, list[float]]) -> float:  # noqa: ANN001
    """One frame in process: render, readback and the worker's encoder; ms, its parts in
    ``parts``."""
    from server.render.png import encode_frame

    start = time.perf_counter()
    frame = renderer.render(preset)
    encoded = time.perf_counter()
    encode_frame(frame.pixels)  # the worker's encoder
    end = time.perf_counter()
    parts.setdefault("render", []).append(frame.render_ms)
    parts.setdefault("encode", []).append((end - encoded) * 1000)
    return (end - start) * 1000


def server_frame(client: httpx.Client, body: dict, parts: dict[str, list[float]]) -> float:
    """One POST /api/render; ms, the server's own figures (its headers) in ``parts``."""
    start = time.perf_counter()
    reply = client.post("/api/render", json=body)
    reply.raise_for_status()
    wall = (time.perf_counter() - start) * 1000
    for key in ("render", "encode", "worker", "roundtrip"):
        parts.setdefault(key, []).append(float(reply.headers[f"x-{key}-ms"]))
    return wall


def floor(renderer, preset: Preset, runs: int, parts: dict[str, list[float]]) -> list[float]:  # noqa: ANN001
    for _ in range(3):  # warm: compile, upload, allocate
        floor_frame(renderer, preset, {})
    cpu = time.process_time()
    times = [floor_frame(renderer, preset, parts) for _ in range(runs)]
    parts.setdefault("cpu", []).append((time.process_time() - cpu) * 1000 / runs)
    return times


def light_client(url: str, body: dict, runs: int, warm: int = 3) -> list[float]:
    """The same requests from the standard library's http.client on one kept-alive connection:
    what the server side costs without most of httpx's own (extra information: the goal's
    figure is httpx's)."""
    import http.client
    from urllib.parse import urlsplit

    parts = urlsplit(url)
    data = json.dumps(body).encode()
    headers = {"Content-Type": "application/json", "Host": parts.netloc}
    conn = http.client.HTTPConnection(parts.hostname, parts.port, timeout=30)
    times = []
    try:
        for i in range(warm + runs):
            start = time.perf_counter()
            conn.request("POST", "/api/render", data, headers)
            reply = conn.getresponse()
            reply.read()
            if reply.status != 200:
                raise RuntimeError(f"POST /api/render answered {reply.status}")
            if i >= warm:
                times.append((time.perf_counter() - start) * 1000)
    finally:
        conn.close()
    return times


def through_server(
    body: dict,
    runs: int,
    parts: dict[str, list[float]],
    memory_out: dict[str, object],
    light: list[float] | None = None,
) -> list[float]:
    with (
        tempfile.TemporaryDirectory() as tmp,
        dev_server({}, Path(tmp) / "server.log") as dev,
        httpx.Client(base_url=dev.url, timeout=30) as client,
    ):
        for _ in range(3):
            client.post("/api/render", json=body).raise_for_status()
        pids = [dev.process.pid, *descendants(dev.process.pid)]
        active = client.get("/healthz").json()["worker_pid"]
        cpu_before = {pid: cpu_ms(pid) for pid in pids}
        client_cpu = time.process_time()
        times = [server_frame(client, body, parts) for _ in range(runs)]
        parts.setdefault("cpu client", []).append((time.process_time() - client_cpu) * 1000 / runs)
        named = roles(dev.process.pid, active)
        for role, pid in named.items():
            if pid in cpu_before:
                used = (cpu_ms(pid) - cpu_before[pid]) / runs
                parts.setdefault(f"cpu {role}", []).append(used)
        memory_out.clear()
        memory_out.update({role: memory(pid) for role, pid in named.items()})
        if light is not None:
            light += light_client(dev.url, body, runs)
        return times


def interleaved(
    renderer,  # noqa: ANN001
    preset: Preset,
    body: dict,
    runs: int,
    fparts: dict[str, list[float]],
    sparts: dict[str, list[float]],
    memory_out: dict[str, object],
    light: list[float] | None,
) -> tuple[list[float], list[float]]:
    """One frame in process, then the same through the server (then from http.client), frame
    after frame: on this shared machine the speed changes within seconds (a round of 40 frames
    can run 30 % apart from the next), so each pair sees the same moment."""
    floor_ms, server_ms = [], []
    with (
        tempfile.TemporaryDirectory() as tmp,
        dev_server({}, Path(tmp) / "server.log") as dev,
        httpx.Client(base_url=dev.url, timeout=30) as client,
    ):
        for _ in range(3):  # warm: compile, upload, allocate, on both sides
            floor_frame(renderer, preset, {})
            server_frame(client, body, {})
        active = client.get("/healthz").json()["worker_pid"]
        for _ in range(runs):
            floor_ms.append(floor_frame(renderer, preset, fparts))
            server_ms.append(server_frame(client, body, sparts))
            if light is not None:
                light += light_client(dev.url, body, 1, warm=0)
        named = roles(dev.process.pid, active)
        memory_out.clear()
        memory_out.update({role: memory(pid) for role, pid in named.items()})
    return floor_ms, server_ms


def encoder_table(pixels) -> list[tuple[int, float, int]]:  # noqa: ANN001
    from server.render.png import encode_png

    rows = []
    for level in (0, 1, 3, 6, 9):
        times = []
        for _ in range(10):
            start = time.perf_counter()
            data = encode_png(pixels, level)
            times.append((time.perf_counter() - start) * 1000)
        rows.append((level, median(times), len(data)))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scene", choices=("torus", "teapot"), default="torus")
    parser.add_argument("--runs", type=int, default=40, help="frames per round, each side")
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds")
    parser.add_argument("--samples", type=int, choices=(1, 2, 4, 8), help="override MSAA")
    parser.add_argument(
        "--light-client",
        action="store_true",
        help="also time the same requests from http.client after httpx's, each round "
        "(extra information; the ratio is httpx's)",
    )
    parser.add_argument(
        "--interleave",
        action="store_true",
        help="one server for the run, a floor frame and a request in turn (each pair at the "
        "same moment) instead of alternating rounds of --runs frames; no CPU split",
    )
    args = parser.parse_args()
    body = scene(args.scene, args.samples)
    preset = Preset.model_validate(body)
    renderer = in_process_renderer()
    triangles = renderer.mesh(preset.scene.mesh.source, preset.scene.mesh.detail).triangle_count
    floor_ms: list[float] = []
    server_ms: list[float] = []
    fparts: dict[str, list[float]] = {}
    sparts: dict[str, list[float]] = {}
    mem: dict[str, object] = {}
    light: list[float] | None = [] if args.light_client else None
    for round_no in range(1, args.rounds + 1):
        if args.interleave:
            f, s = interleaved(renderer, preset, body, args.runs, fparts, sparts, mem, light)
        else:
            f = floor(renderer, preset, args.runs, fparts)
            s = through_server(body, args.runs, sparts, mem, light)
        floor_ms += f
        server_ms += s
        print(
            f"round {round_no}: floor {median(f):.1f} ms, server {median(s):.1f} ms, "
            f"ratio {median(s) / median(f):.2f}x",
            flush=True,
        )
    f_med, s_med = median(floor_ms), median(server_ms)
    fm = {k: median(v) for k, v in fparts.items()}
    sm = {k: median(v) for k, v in sparts.items()}
    print(
        f"\nscene {args.scene}: two-tone cel, {preset.width}x{preset.height}, "
        f"{preset.samples}x MSAA, {triangles} triangles; {args.runs} frames x {args.rounds} "
        "rounds each side"
    )
    print(f"in-process floor (render+readback+PNG): {f_med:.1f} ms, p95 {p95(floor_ms):.1f}")
    print(f"POST /api/render via the server:         {s_med:.1f} ms, p95 {p95(server_ms):.1f}")
    print(f"ratio server/floor: {s_med / f_med:.2f}x  (goal <= 1.10x)")
    if light:
        print(
            f"extra, not the goal's figure: the same POST from http.client {median(light):.1f} ms, "
            f"p95 {p95(light):.1f}, ratio {median(light) / f_med:.2f}x"
        )
    own = sm["worker"] - sm["render"] - sm["encode"]
    pipe = sm["roundtrip"] - sm["worker"]
    http = s_med - sm["roundtrip"]
    print("where a request's time goes (medians, ms):")
    print(f"  render + readback  floor {fm['render']:6.2f}   in the worker {sm['render']:6.2f}")
    print(f"  PNG encode         floor {fm['encode']:6.2f}   in the worker {sm['encode']:6.2f}")
    print(f"  the rest of the job in the worker (unpickling, validation, the reply) {own:6.2f}")
    print(f"  the pipe both ways, the web side's wait for it                      {pipe:6.2f}")
    print(f"  HTTP, routing, validation, the response, the client              {http:6.2f}")
    print(f"  total over the floor {s_med - f_med:+.2f}")
    if not args.interleave:
        print("CPU time per frame (ms):")
        print(f"  floor process {fm['cpu']:.2f}")
        cpu_rows = {k.removeprefix("cpu "): v for k, v in sm.items() if k.startswith("cpu ")}
        print("  server: " + ", ".join(f"{k} {v:.2f}" for k, v in cpu_rows.items()))
        print(f"  server all processes {sum(v for k, v in cpu_rows.items() if k != 'client'):.2f}")
    print("server processes after the last round (MiB):")
    for role, m in mem.items():
        print(f"  {role:18} PSS {m.pss:6.1f}  anon {m.pss_anon:6.1f}  peak RSS {m.hwm:6.1f}")
    print(f"  total PSS {sum(m.pss for m in mem.values()):.1f}")
    print("PNG encoder (Pillow zlib) on the frame:")
    for level, ms, size in encoder_table(renderer.render(preset).pixels):
        print(f"  level {level}: {ms:6.2f} ms  {size / 1024:7.1f} KiB")
    print(f"load average {os.getloadavg()[0]:.1f}")
    print(json.dumps({"floor_ms": f_med, "server_ms": s_med, "ratio": s_med / f_med}))


if __name__ == "__main__":
    main()
