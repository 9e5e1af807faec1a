"""What the web process itself costs per POST /api/render, without a render in the way.

The app is served by uvicorn as ``toonlab serve`` serves it (its HTTP protocol, log level and
access log), but its worker pool is a stand-in that answers every job at once with a 7 KiB
"PNG", so a request's time is HTTP, routing, validation, the thread hop and the response only.
One httpx client posts the torus preset (bench/render_latency.py's body) one request at
a time. Printed per run: the client's median wall time per request and the web process's CPU
time per request (user + system over all its requests: fine-grained where render_latency.py's
40 frames a round give 0.25 ms steps).

``--trees A,B`` runs each tree's own server code in turn, alternating (before/after on a
shared machine). Run: .venv/bin/python bench/serving_overhead.py [--requests N --runs R]
[--trees DIR,DIR]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.processes import cpu_ms  # noqa: E402
from bench.render_latency import scene  # noqa: E402
from server.devserver import child_env, free_port, wait_until_up  # noqa: E402

# Run by the server subprocess, in the tree it serves (its cwd and PYTHONPATH).
SERVER = r"""
import os, sys
sys.path.insert(0, os.getcwd())
import uvicorn
from server.api.app import create_app
from server.api.security import http_protocol
from server.cli import _log_to_stderr
from server.config import get_settings

PNG = b"\x89PNG" + os.urandom(7000)


class InstantPool:
    active_pid = 1
    replacements = 0

    def launch(self): pass
    def start(self): pass
    def close(self): pass

    def call(self, job, deadline=None):
        return {"ok": True, "png": PNG, "render_ms": 18.0, "encode_ms": 4.0,
                "built": {"programs": 0}, "passes": [{"name": "final", "ms": 1.0}]}


_log_to_stderr()
app = create_app(get_settings(), InstantPool())
uvicorn.run(app, host="127.0.0.1", port=int(sys.argv[1]), ws_per_message_deflate=False,
            http=http_protocol(), log_level="info")
"""


def one_run(tree: Path, requests: int) -> tuple[float, float]:
    port = free_port()
    server = subprocess.Popen(
        [sys.executable, "-c", SERVER, str(port)],
        cwd=tree,
        env=child_env({}, tree),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        url = f"http://127.0.0.1:{port}"
        wait_until_up(url, server, 60)
        body = scene("torus", None)
        with httpx.Client(base_url=url, timeout=30) as client:
            for _ in range(100):  # warm
                client.post("/api/render", json=body).raise_for_status()
            cpu_before = cpu_ms(server.pid)
            times = []
            for _ in range(requests):
                start = time.perf_counter()
                client.post("/api/render", json=body).raise_for_status()
                times.append((time.perf_counter() - start) * 1000)
            web_cpu = (cpu_ms(server.pid) - cpu_before) / requests
        return statistics.median(times), web_cpu
    finally:
        server.terminate()
        server.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--requests", type=int, default=2000, help="timed requests per run")
    parser.add_argument("--runs", type=int, default=3, help="runs per tree, alternating")
    parser.add_argument("--trees", default=str(ROOT), help="comma-separated checkouts")
    args = parser.parse_args()
    trees = [Path(t).resolve() for t in args.trees.split(",")]
    for run in range(1, args.runs + 1):
        for tree in trees:
            wall, web = one_run(tree, args.requests)
            print(
                f"run {run} {tree.name:12} request {wall:.3f} ms (client wall, median)  "
                f"web process CPU {web:.3f} ms/request  load {os.getloadavg()[0]:.2f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
