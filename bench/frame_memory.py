"""Render-target memory: the longest chain the schema allows, and a worker fed new sizes.

    .venv/bin/python bench/frame_memory.py [--size 2048] [--samples 8] [--checkout DIR]

1. The longest chain (8 edge entries, 15 blooms and a depth of field: every edge and post slot,
   the widest post steps) at SIZE², rgba32f, SAMPLES× MSAA: the render-target bytes in use at
   once (the pool's peak) with targets reused along the chain, against the same frame with
   every target kept (what the renderer did before the frame graph: one target per pass
   name); and the worker process's peak resident memory for both.
2. 14 renders of a 2048² rgba32f 8× MSAA frame, each at a new height: resident memory after
   each, with the pool bounded in bytes (TOONLAB_TARGET_CACHE_MB) against the count-bounded
   cache the renderer had before (``--checkout`` runs another checkout's renderer, e.g. main's,
   in the same way, where its Renderer takes a ``planner``).

Each run is a fresh process (its peak RSS is its own). Prints figures and ratios.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
MiB = 1024 * 1024

CHILD = r"""
import json, resource, sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
from server.preset import Preset
from server.render.gl_context import create_context
from server.render.renderer import Renderer
import server.pipeline as pipeline
try:
    import server.targets as targets
except ImportError:  # a checkout from before server/targets.py
    targets = pipeline
build = getattr(pipeline, "build_graph", None) or getattr(pipeline, "plan_frame")
repo = Path(sys.argv[1]); mode = sys.argv[2]; size = int(sys.argv[3]); samples = int(sys.argv[4])
try:  # as the worker does (render/malloc_tuning.py), where the checkout has it
    from server.render import malloc_tuning
    malloc_tuning.tune()
except ImportError:
    pass
ctx = create_context()
r = Renderer(ctx, repo / "shaders", repo / "meshes", Path("/tmp/toonlab-bench-up"), planner=build)
def rss():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
def chain(height):
    return Preset.model_validate({
        "size": [size, height], "samples": samples, "hdr": "rgba32f",
        "edges": [{"technique": "surface_angle"}] * 8,
        "post": [{"technique": "bloom"}] * 15 + [{"technique": "dof"}],
    })
out = {}
if mode in ("reuse", "keep"):
    p = chain(size)
    keep = targets.available_targets(p) if mode == "keep" else ()
    frame = r.render(p, keep=keep) if hasattr(r, "pool") else r.render(p)
    out["target_bytes"] = getattr(frame, "target_bytes", None)
    out["rss"] = rss()
else:  # sizes
    plain = lambda h: Preset.model_validate(
        {"size": [2048, h], "samples": 8, "hdr": "rgba32f"})
    out["rss"] = []
    for h in range(1400, 1400 + 46 * 14, 46):
        r.render(plain(h))
        with open("/proc/self/status") as f:
            now = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmRSS"))
        out["rss"].append(now)
print(json.dumps(out))
"""


def child(checkout: Path, mode: str, size: int, samples: int) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", CHILD, str(checkout), mode, str(size), str(samples)],
        capture_output=True,
        text=True,
        cwd=checkout,
        check=False,
    )
    if done.returncode:
        raise SystemExit(done.stderr[-2000:])
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=2048)
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--checkout", type=Path, help="another checkout to compare (e.g. main)")
    ap.add_argument("--skip-sizes", action="store_true")
    args = ap.parse_args()
    print(f"longest chain at {args.size}², rgba32f, {args.samples}x MSAA")
    reuse = child(REPO, "reuse", args.size, args.samples)
    keep = child(REPO, "keep", args.size, args.samples)
    print(f"  targets in use at once, reused:  {reuse['target_bytes'] / MiB:9.0f} MiB")
    print(f"  targets in use at once, all kept: {keep['target_bytes'] / MiB:9.0f} MiB")
    print(f"  ratio kept / reused: {keep['target_bytes'] / reuse['target_bytes']:.1f}x")
    print(f"  worker peak RSS, reused {reuse['rss'] / MiB:.0f} MiB", end=", ")
    print(f"all kept {keep['rss'] / MiB:.0f} MiB")
    if args.checkout:
        other = child(args.checkout, "reuse", args.size, args.samples)
        print(f"  worker peak RSS, {args.checkout}: {other['rss'] / MiB:.0f} MiB")
    if args.skip_sizes:
        return
    print("14 heights of a 2048-wide rgba32f 8x frame: RSS after each (MiB)")
    for name, checkout in (("this", REPO), (str(args.checkout), args.checkout)):
        if checkout is None:
            continue
        rss = child(checkout, "sizes", args.size, args.samples)["rss"]
        print(f"  {name:>12}: " + " ".join(f"{v / MiB:.0f}" for v in rss))


if __name__ == "__main__":
    main()
