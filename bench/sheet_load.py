"""What a contact sheet costs everyone else: /healthz latency while POST /api/sheet runs.

Through a real `toonlab serve`: /healthz is asked every 20 ms, first for IDLE_S seconds with
nothing else running (the machine's own noise), then while

1. an 81-cell sheet of 512x512 cells renders and composes (9 thresholds x 9 lit colours of
   the default preset): the healthz latency over the whole sheet and over its last seconds,
   where the cells are assembled and the sheet encoded;
2. a sheet of two entries whose labels are 2,000 characters long (one column label, one row
   label): its status and the worst healthz latency meanwhile;
3. a sheet with one 200,000-character row label: its status, the sheet's width when it is
   made, and the web process's peak memory (VmHWM) afterwards.

Run: .venv/bin/python bench/sheet_load.py [--side 512 --steps 9]
"""

from __future__ import annotations

import argparse
import asyncio
import io
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.processes import memory  # noqa: E402
from server.devserver import dev_server  # noqa: E402

PRESET = json.loads((ROOT / "presets" / "cel-two-tone-teapot.json").read_text())
COLOURS = ["#f08c3c", "#3c8cf0", "#ff0000", "#00ff00", "#0000ff", "#ffff00", "#ff00ff"]
COLOURS += ["#00ffff", "#808080"]
PING_S = 0.02
TAIL_S = 3.0  # the last seconds of a sheet: assembling and encoding it
IDLE_S = 10.0


async def ping(client: httpx.AsyncClient, stop: asyncio.Event, out: list) -> None:
    while not stop.is_set():
        start = time.perf_counter()
        await client.get("/healthz", timeout=120)
        out.append((start, (time.perf_counter() - start) * 1000))
        await asyncio.sleep(PING_S)


async def during(client: httpx.AsyncClient, body: dict) -> tuple[httpx.Response, list, float]:
    """The sheet's answer, the healthz (start, ms) samples taken while it ran, its end."""
    samples: list[tuple[float, float]] = []
    stop = asyncio.Event()
    pinger = asyncio.create_task(ping(client, stop, samples))
    try:
        answer = await client.post("/api/sheet", json=body, timeout=900)
    finally:
        end = time.perf_counter()
        stop.set()
        await pinger
    return answer, [s for s in samples if s[0] < end], end


def figures(samples: list, end: float) -> str:
    ms = [m for _, m in samples]
    # Answered in the last seconds (a request stuck since earlier counts there too).
    tail = [m for t, m in samples if t + m / 1000 > end - TAIL_S] or [0.0]
    over = sum(m > 100 for m in ms)
    return (
        f"healthz n={len(ms)} median {statistics.median(ms):.1f} ms, max {max(ms):.1f} ms, "
        f"{over} over 100 ms; last {TAIL_S:g} s max {max(tail):.1f} ms"
    )


def png_width(data: bytes) -> int | str:
    from PIL import Image

    try:
        return Image.open(io.BytesIO(data)).size[0]
    except Exception:
        return "-"


async def main(side: int, steps: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = {"TOONLAB_CACHE_DIR": f"{tmp}/cache", "TOONLAB_JOB_DEADLINE_S": "30"}
        with dev_server(env, Path(tmp) / "server.log") as dev:
            async with httpx.AsyncClient(base_url=dev.url) as client:
                await client.post("/api/render", json={**PRESET, "size": [64, 64]})  # warm
                # The machine's own noise: healthz with nothing else running.
                idle: list[tuple[float, float]] = []
                stop = asyncio.Event()
                pinger = asyncio.create_task(ping(client, stop, idle))
                await asyncio.sleep(IDLE_S)
                stop.set()
                await pinger
                print(f"idle {IDLE_S:g} s: " + figures(idle, time.perf_counter()))
                big = {
                    "preset": PRESET,
                    "params": [
                        {"path": "material.params.threshold", "range": [0.1, 0.9, steps]},
                        {"path": "material.params.lit_color", "values": COLOURS[:steps]},
                    ],
                    "cell_size": [side, side],
                }
                start = time.perf_counter()
                answer, samples, end = await during(client, big)
                print(
                    f"{steps * steps} cells of {side}x{side}: {answer.status_code} in "
                    f"{end - start:.1f} s, sheet {len(answer.content) / 1e6:.1f} MB; "
                    + figures(samples, end)
                )
                for chars in (2000,):
                    label = "x" * chars
                    body = {
                        "preset": PRESET,
                        "params": [
                            {"path": "edges", "entries": [{"technique": "sobel", "label": label}]},
                            {"path": "material", "entries": [{"technique": "cel", "label": label}]},
                        ],
                        "cell_size": [64, 64],
                    }
                    answer, samples, end = await during(client, body)
                    print(
                        f"labels of {chars} chars: {answer.status_code}; " + figures(samples, end)
                    )
                row = "y" * 200_000
                body = {
                    "preset": PRESET,
                    "params": [
                        {"path": "material.params.threshold", "values": [0.5]},
                        {"path": "material", "entries": [{"technique": "cel", "label": row}]},
                    ],
                    "cell_size": [64, 64],
                }
                answer, samples, end = await during(client, body)
                width = png_width(answer.content) if answer.status_code == 200 else "-"
                print(
                    f"a 200,000-char row label: {answer.status_code}, sheet width {width} px, "
                    f"web process VmHWM {memory(dev.process.pid).hwm:.0f} MiB; "
                    + figures(samples, end)
                )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--side", type=int, default=512)
    parser.add_argument("--steps", type=int, default=9)
    args = parser.parse_args()
    asyncio.run(main(args.side, args.steps))
