"""Streams against requests: how many REST requests are served while N pages stream.

For each stream count N (default 12, 16, 20, 24) this starts nothing new: one `toonlab serve`
(server/devserver.py) on loopback serves the whole run. N WebSocket clients stream like a page
dragging a slider (a new state the moment the last frame arrived, then its ack), while a few
REST clients loop over `POST /api/render`, `POST /api/meshes` (a small OBJ upload) and
`GET /api/gl` for a fixed time. Prints, per N, the requests served (200/201) out of those
sent, the status codes of the rest, and the frames the streams got. Figures, not assertions.

Run: .venv/bin/python bench/stream_load.py [--streams 12 16 20 24] [--seconds 8] [--clients 4]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import httpx
import websockets

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server.devserver import dev_server  # noqa: E402

TOKEN = "bench-token"
# A small scene: the figure is about who gets the worker, not how fast it renders.
PRESET = {
    "size": [96, 96],
    "scene": {"mesh": {"source": "builtin:sphere", "detail": 32}},
    "material": {"technique": "cel", "params": {"threshold": 0.5}},
}
OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


async def stream(url: str, stop: float, frames: Counter) -> None:
    """One page: a state, wait for its frame, ack it, the next state; until `stop`."""
    ws_url = url.replace("http://", "ws://") + f"/api/stream?token={TOKEN}"
    async with websockets.connect(ws_url, origin=url, max_size=None) as ws:
        await ws.recv()  # hello
        seq = 0
        while time.monotonic() < stop:
            seq += 1
            threshold = 0.2 + 0.6 * ((seq % 20) / 20)
            preset = {
                **PRESET,
                "material": {"technique": "cel", "params": {"threshold": threshold}},
            }
            await ws.send(json.dumps({"type": "state", "seq": seq, "preset": preset}))
            while True:  # skip "changed" and the like
                try:
                    message = json.loads(await asyncio.wait_for(ws.recv(), stop - time.monotonic()))
                except TimeoutError:
                    return
                if message["type"] in ("frame", "error"):
                    break
            if message["type"] == "frame":
                await ws.recv()  # the PNG
                frames["frames"] += 1
                await ws.send(json.dumps({"type": "ack", "seq": seq, "frame": message["frame"]}))
            else:
                frames[f"error {message['status']}"] += 1


async def requests(url: str, stop: float, i: int, codes: Counter) -> None:
    """One REST client, round robin over a render, an upload and /api/gl; until `stop`."""
    headers = {"X-Toonlab-Token": TOKEN}
    async with httpx.AsyncClient(base_url=url, timeout=30.0, headers=headers) as client:
        n = i
        while time.monotonic() < stop:
            n += 1
            kind = ("render", "upload", "gl")[n % 3]
            try:
                if kind == "render":
                    r = await client.post("/api/render", json=PRESET)
                elif kind == "upload":
                    r = await client.post(
                        "/api/meshes",
                        params={"filename": "tri.obj"},
                        content=OBJ,
                        headers={"content-type": "application/octet-stream"},
                    )
                else:
                    r = await client.get("/api/gl")
                codes[(kind, r.status_code)] += 1
            except httpx.HTTPError as exc:
                codes[(kind, type(exc).__name__)] += 1


async def one_round(url: str, n_streams: int, seconds: float, clients: int) -> dict:
    stop = time.monotonic() + seconds
    frames: Counter = Counter()
    codes: Counter = Counter()
    tasks = [stream(url, stop, frames) for _ in range(n_streams)]
    tasks += [requests(url, stop, i, codes) for i in range(clients)]
    results = await asyncio.gather(*tasks, return_exceptions=True)
    failed = [r for r in results if isinstance(r, BaseException)]
    served = sum(v for (_, code), v in codes.items() if code in (200, 201))
    return {
        "streams": n_streams,
        "served": served,
        "sent": sum(codes.values()),
        "codes": dict(sorted(((f"{k} {c}", v) for (k, c), v in codes.items()))),
        "frames": frames["frames"],
        "stream_errors": {k: v for k, v in frames.items() if k != "frames"},
        "client_failures": [repr(f)[:120] for f in failed],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--streams", type=int, nargs="+", default=[12, 16, 20, 24])
    parser.add_argument("--seconds", type=float, default=8.0)
    parser.add_argument("--clients", type=int, default=4)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        env = {
            "TOONLAB_TOKEN": TOKEN,
            "TOONLAB_UPLOADS_DIR": str(Path(tmp) / "uploads"),
            "TOONLAB_MESHES_DIR": str(Path(tmp) / "meshes"),
        }
        with dev_server(env, Path(tmp) / "server.log") as server:
            httpx.post(f"{server.url}/api/render", json=PRESET, timeout=60)  # warm the worker
            print(f"{'streams':>7} {'served':>7} {'sent':>7} {'frames':>7}  codes")
            for n in args.streams:
                row = asyncio.run(one_round(server.url, n, args.seconds, args.clients))
                print(
                    f"{row['streams']:>7} {row['served']:>7} {row['sent']:>7} {row['frames']:>7}"
                    f"  {row['codes']}"
                )
                if row["stream_errors"] or row["client_failures"]:
                    print(f"        stream errors {row['stream_errors']}")
                    print(f"        client failures {row['client_failures']}")


if __name__ == "__main__":
    main()
