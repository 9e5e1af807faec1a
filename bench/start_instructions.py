"""The start's CPU work in instructions (valgrind's callgrind): a figure this shared machine
cannot blur.

Wall and CPU times of a start move by 20-30 % from one minute to the next here (bench/README.md),
more than most changes to it; an instruction count is the same on every run. Two parts, each in
a fresh interpreter under ``valgrind --tool=callgrind``:

- web: what ``toonlab serve``'s web process does before its first answer: the settings and the
  preset's models, FastAPI and the routes, ``create_app`` (with a stand-in pool), one
  ``GET /healthz`` through the app, with the collector as serve has it (server/startup_gc.py;
  a checkout without it runs with the collector on)
- fork server: the render core's preload (server/worker/preload.py) as the fork server imports it

``--compare DIR`` counts another checkout too (a copy of main, to compare before and after).
Needs valgrind (apt-get install valgrind). About a minute a part on this machine (callgrind runs
~50x slower); the parts of both checkouts run two at a time.
Run: .venv/bin/python bench/start_instructions.py [--compare DIR]
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

WEB = r"""
import asyncio, importlib.util, sys
sys.path.insert(0, sys.argv[1])
gc_spec = importlib.util.find_spec("server.startup_gc")
startup_gc = importlib.import_module("server.startup_gc") if gc_spec else None
if startup_gc: startup_gc.pause()
import server.cli, server.config, server.preset, server.api.app, uvicorn
from server.api.app import create_app

class Pool:
    active_pid = 1
    replacements = 0
    def launch(self): pass
    def start(self): pass
    def close(self): pass

app = create_app(pool=Pool())
if startup_gc: startup_gc.settle()
scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1", "method": "GET",
         "scheme": "http", "path": "/healthz", "raw_path": b"/healthz", "query_string": b"",
         "root_path": "", "headers": [(b"host", b"127.0.0.1:8000")],
         "client": ("127.0.0.1", 5000), "server": ("127.0.0.1", 8000), "state": {}}
sent = []
async def receive(): return {"type": "http.request", "body": b"", "more_body": False}
async def send(message): sent.append(message)
asyncio.run(app(scope, receive, send))
assert sent[0]["status"] == 200, sent
"""

PRELOAD = r"""
import sys
sys.path.insert(0, sys.argv[1])
import server.worker.preload
"""

PARTS = {"web (to its first answer)": WEB, "fork server (preload)": PRELOAD}


def instructions(script: str, root: Path) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        done = subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                f"--callgrind-out-file={tmp}/out",
                sys.executable,
                "-c",
                script,
                str(root),
            ],
            cwd=root,
            capture_output=True,
            text=True,
        )
    found = re.search(r"Collected : (\d+)", done.stderr)
    if done.returncode or not found:
        raise RuntimeError(f"callgrind failed in {root}:\n{done.stderr[-2000:]}")
    return int(found.group(1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--compare", type=Path, help="another checkout, counted the same way")
    args = parser.parse_args()
    if shutil.which("valgrind") is None:
        sys.exit("needs valgrind (apt-get install valgrind)")
    roots = [ROOT, *([args.compare.resolve()] if args.compare else [])]
    jobs = [(part, root) for part in PARTS for root in roots]
    with ThreadPoolExecutor(2) as pool:
        counted = pool.map(lambda job: instructions(PARTS[job[0]], job[1]), jobs)
        counts = dict(zip(jobs, counted, strict=True))
    print("instructions (G), callgrind:")
    for part in PARTS:
        cells = [f"{root.name} {counts[part, root] / 1e9:.3f}" for root in roots]
        ratio = (
            f"  ratio {counts[part, roots[0]] / counts[part, roots[1]]:.3f}"
            if len(roots) == 2
            else ""
        )
        print(f"  {part:28} " + "   ".join(cells) + ratio)


if __name__ == "__main__":
    main()
