"""The PNG's way back from the worker: through the pipe (the protocol's send_message, as now)
against a shared-memory handoff, by payload size.

A child process answers each job with a reply of the worker's shape carrying ``size`` bytes:
either inside the message (``send_message``: pickled below 256 KiB, sent raw after it from
there) or written into a ``multiprocessing.shared_memory`` block made once, the message
carrying only its length, and the parent copying the bytes out (as the web process would, to
answer them). Printed: the median round trip a job (µs) each way, over ``--jobs`` jobs, the
two ways alternating in rounds, for sizes from a 512² toon frame's PNG (~9 KiB with ISA-L) to a
2048² frame of noise (12 MiB).

Run: .venv/bin/python bench/png_handoff.py [--jobs N --rounds R]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import statistics
import sys
import time
from multiprocessing.connection import Connection
from multiprocessing.shared_memory import SharedMemory
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server.worker.protocol import recv_message, send_message  # noqa: E402

SIZES = (9 * 1024, 64 * 1024, 768 * 1024, 12 * 1024 * 1024)


def child(conn: Connection, shm_name: str) -> None:
    shm = SharedMemory(shm_name)
    payloads = {n: bytes(range(256)) * (n // 256) for n in SIZES}
    try:
        while True:
            job = recv_message(conn)
            if job["op"] == "stop":
                break
            data = payloads[job["size"]]
            reply = {"ok": True, "render_ms": 1.0, "encode_ms": 0.1, "built": {}, "passes": []}
            if job["op"] == "shm":
                shm.buf[: len(data)] = data
                send_message(conn, {**reply, "png_shm": len(data)})
            else:
                send_message(conn, {**reply, "png": data})
    finally:
        shm.close()


def round_trips(conn: Connection, shm: SharedMemory, op: str, size: int, jobs: int) -> list[float]:
    out = []
    for _ in range(jobs):
        start = time.perf_counter()
        send_message(conn, {"op": op, "size": size, "preset": {"size": [512, 512]}})
        reply = recv_message(conn)
        png = bytes(shm.buf[: reply["png_shm"]]) if op == "shm" else reply["png"]
        out.append((time.perf_counter() - start) * 1e6)
        assert len(png) == size
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--jobs", type=int, default=300, help="jobs a round, each way")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    shm = SharedMemory(create=True, size=max(SIZES))
    ours, theirs = mp.Pipe()
    proc = mp.get_context("spawn").Process(target=child, args=(theirs, shm.name))
    proc.start()
    try:
        results: dict[tuple[str, int], list[float]] = {}
        for _ in range(args.rounds):
            for size in SIZES:
                for op in ("pipe", "shm"):
                    jobs = args.jobs if size < 1 << 20 else max(20, args.jobs // 10)
                    results.setdefault((op, size), []).extend(
                        round_trips(ours, shm, op, size, jobs)
                    )
        send_message(ours, {"op": "stop"})
        proc.join(10)
    finally:
        shm.close()
        shm.unlink()
    print("| payload | pipe (send_message) µs | shared memory µs | shm / pipe |")
    print("| --- | --- | --- | --- |")
    for size in SIZES:
        pipe = statistics.median(results[("pipe", size)])
        mem = statistics.median(results[("shm", size)])
        print(f"| {size / 1024:.0f} KiB | {pipe:.0f} | {mem:.0f} | {mem / pipe:.2f} |")


if __name__ == "__main__":
    main()
