"""Where a frame's time goes, per phase, through REST and through the live stream.

One `toonlab serve` (server/devserver.py) on loopback; a preset (default: the default preset,
cel-two-tone-teapot, 512², 4× MSAA) asked ``--frames`` times by one httpx client
(``POST /api/render``, one at a time), then streamed as a page dragging its threshold would
(``WS /api/stream``: a state, its frame, its ack, the next state). Each frame's phases come from
the server's own figures: the worker's render less its readback, the readback (glReadPixels,
which also waits for the queued draws), the PNG encode, the rest of the job in the worker
(``X-Worker-Ms`` less those: unpickling, the preset's validation, the reply), the round trip
less the job (the pipe both ways and the web side's wait for it), and what is left of the
client's wall time (HTTP or the WebSocket: the web process, the client, the socket).
Printed: a table of medians (ms and share of the frame) and the renderer that drew them, so a
run on a GPU machine shows the serving path's share at once.

Run: .venv/bin/python bench/frame_phases.py [--preset NAME] [--frames N] [--rounds R]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import httpx
import websockets

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server.devserver import dev_server  # noqa: E402

TOKEN = "bench-token"
PHASES = (
    "render (draw)",
    "readback",
    "PNG encode",
    "worker's own (job, reply)",
    "pipe, web's wait",
    "HTTP / WebSocket",
)
KEYS = ("render", "readback", "encode", "worker", "roundtrip")
Sample = dict[str, float]


def phases(
    wall: float, render: float, readback: float, encode: float, worker: float, trip: float
) -> Sample:
    return {
        "render (draw)": render - readback,
        "readback": readback,
        "PNG encode": encode,
        "worker's own (job, reply)": worker - render - encode,
        "pipe, web's wait": trip - worker,
        "HTTP / WebSocket": wall - trip,
        "frame": wall,
    }


def with_threshold(preset: dict, i: int) -> dict:
    """The preset with its threshold moved a little (a drag), when its material has one."""
    params = dict(preset["material"].get("params", {}))
    if "threshold" in params:
        params["threshold"] = 0.35 + 0.3 * ((i % 20) / 20)
    return {**preset, "material": {**preset["material"], "params": params}}


def rest(url: str, preset: dict, frames: int) -> list[Sample]:
    out = []
    with httpx.Client(base_url=url, timeout=60) as client:
        for i in range(3 + frames):
            start = time.perf_counter()
            reply = client.post("/api/render", json=preset)
            wall = (time.perf_counter() - start) * 1000
            reply.raise_for_status()
            h = reply.headers
            if i >= 3:
                got = (float(h[f"x-{k}-ms"]) for k in KEYS)
                out.append(phases(wall, *got))
    return out


async def stream(url: str, preset: dict, frames: int) -> list[Sample]:
    out = []
    ws_url = url.replace("http://", "ws://") + f"/api/stream?token={TOKEN}"
    async with websockets.connect(ws_url, origin=url, max_size=None) as ws:
        await ws.recv()  # hello
        for seq in range(1, 4 + frames):
            message = {"type": "state", "seq": seq, "preset": with_threshold(preset, seq)}
            start = time.perf_counter()
            await ws.send(json.dumps(message))
            while True:  # skip "changed" and the like
                meta = json.loads(await ws.recv())
                if meta["type"] in ("frame", "error"):
                    break
            if meta["type"] == "error":
                raise RuntimeError(f"the stream answered {meta}")
            await ws.recv()  # the PNG
            wall = (time.perf_counter() - start) * 1000
            await ws.send(json.dumps({"type": "ack", "seq": seq, "frame": meta.get("frame")}))
            if seq > 3:
                got = (meta[f"{k}_ms"] for k in KEYS)
                out.append(phases(wall, *got))
    return out


def table(results: dict[str, list[Sample]]) -> None:
    medians = {
        path: {k: statistics.median(s[k] for s in samples) for k in (*PHASES, "frame")}
        for path, samples in results.items()
    }
    print("| phase | " + " | ".join(f"{p} ms | share" for p in medians) + " |")
    print("| --- |" + " --- | --- |" * len(medians))
    for phase in PHASES:
        cells = [f"{m[phase]:.2f} | {m[phase] / m['frame']:.0%}" for m in medians.values()]
        print(f"| {phase} | " + " | ".join(cells) + " |")
    # the phases are medians each: their sum is near the median frame, not equal to it
    cells = [
        f"{m['frame']:.2f} | sum of phases {sum(m[p] for p in PHASES):.2f}"
        for m in medians.values()
    ]
    print("| frame (client's wall time) | " + " | ".join(cells) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--preset", default="cel-two-tone-teapot")
    parser.add_argument("--frames", type=int, default=40, help="frames a round, each path")
    parser.add_argument("--rounds", type=int, default=2, help="alternating rounds")
    args = parser.parse_args()
    preset = json.loads((ROOT / "presets" / f"{args.preset}.json").read_text())
    results: dict[str, list[Sample]] = {"REST": [], "stream": []}
    with tempfile.TemporaryDirectory() as tmp:
        env = {"TOONLAB_TOKEN": TOKEN}
        with dev_server(env, Path(tmp) / "server.log") as server:
            gl = httpx.get(f"{server.url}/api/gl", timeout=60).json()
            for _ in range(args.rounds):
                results["REST"] += rest(server.url, preset, args.frames)
                results["stream"] += asyncio.run(stream(server.url, preset, args.frames))
    size = "x".join(str(v) for v in preset.get("size", [512, 512]))
    print(
        f"{args.preset} ({size}, {preset.get('samples', 4)}x MSAA), "
        f"{args.frames} frames x {args.rounds} rounds a path, medians; "
        f"renderer: {gl.get('renderer', '?')}; load average {os.getloadavg()[0]:.1f}"
    )
    table(results)


if __name__ == "__main__":
    main()
