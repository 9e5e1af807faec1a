"""Candidate image comparisons for `toonlab regress`, on the two kinds of pair they must tell
apart: every preset rendered on Mesa's softpipe against its llvmpipe golden (a
legitimate difference: must pass) and every mutant of tests/mutants.json rendered here against
its original's golden (a visible change: must fail).

    python bench/regress_compare.py [--work DIR] [--no-flip]

Renders go to DIR (default var/bench-compare: softpipe/, mutants/) and are reused when there;
each render runs in a child process with GALLIUM_DRIVER set (softpipe) or unset (the default
renderer). Prints one row per pair with every candidate's figure and the chosen comparison's
verdict, then each candidate's worst legitimate figure against its mutants' figures.
ꟻLIP (``pip install flip-evaluator``, the ``bench`` extra) is measured when installed.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from server.config import REPO_ROOT  # noqa: E402
from server.image_compare import compare, largest_cluster, shift_distance  # noqa: E402
from server.regress import Regression  # noqa: E402
from server.render.png import decode_png  # noqa: E402

GOLDEN = REPO_ROOT / "tests" / "golden"
MUTANTS = REPO_ROOT / "tests" / "mutants.json"


def mutant_presets() -> list[tuple[str, str, dict]]:
    """(mutant name, original preset name, mutated preset JSON) for tests/mutants.json."""
    from server.batch.sweep import resolve, set_path
    from server.preset import Preset
    from server.preset_store import PresetStore

    store = PresetStore(REPO_ROOT / "presets")
    out = []
    for m in json.loads(MUTANTS.read_text())["mutants"]:
        doc = store.load(m["preset"]).model_dump(mode="json")
        if resolve(doc, m["path"], ["mutant"]) == m["value"]:
            raise SystemExit(f"mutant {m['name']} changes nothing")
        set_path(doc, m["path"], m["value"])
        out.append((m["name"], m["preset"], Preset.model_validate(doc).model_dump(mode="json")))
    return out


def render_child(what: str, folder: Path) -> None:
    """In a child process: render the presets (or mutants) into folder, under GALLIUM_DRIVER."""
    from server.config import get_settings
    from server.preset_store import PresetStore
    from server.worker.pool import WorkerPool
    from server.worker.protocol import WorkerConfig

    folder.mkdir(parents=True, exist_ok=True)
    settings = get_settings()
    if what == "presets":
        jobs = [
            (p.name, p.model_dump(mode="json"))
            for p in PresetStore(settings.presets_dir).load_all()[0]
        ]
    else:
        jobs = [(name, doc) for name, _, doc in mutant_presets()]
    pool = WorkerPool(WorkerConfig.from_settings(settings), deadline=300.0, keep_spare=False)
    pool.start()
    try:
        print(f"rendering {len(jobs)} {what} on {pool.gl_info['renderer']}", file=sys.stderr)
        for name, doc in jobs:
            png = pool.call({"op": "render", "preset": doc})["png"]
            (folder / f"{name}.png").write_bytes(png)
    finally:
        pool.close()


def ensure_renders(what: str, folder: Path, driver: str | None) -> None:
    if folder.is_dir() and any(folder.glob("*.png")):
        return
    env = {k: v for k, v in os.environ.items() if k != "GALLIUM_DRIVER"}
    if driver:
        env["GALLIUM_DRIVER"] = driver
    env["PYTHONPATH"] = str(REPO_ROOT)
    subprocess.run(
        [sys.executable, __file__, "--render-child", what, str(folder)], env=env, check=True
    )


def candidates(a: np.ndarray, b: np.ndarray, flip: object, preset: str) -> dict[str, float]:
    """Each candidate's figure for one pair (higher = more different); the chosen comparison
    at the preset's own tolerance where it has one (tests/golden/NAME.tolerance.json)."""
    plain = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=2)
    s16 = a.astype(np.int16)
    g16 = b.astype(np.int16)
    h, w = plain.shape
    pad = np.pad(g16, ((1, 1), (1, 1), (0, 0)), mode="edge")
    nearest = np.min(
        [np.abs(pad[dy : dy + h, dx : dx + w] - s16).max(2) for dy in range(3) for dx in range(3)],
        axis=0,
    )
    padr = np.pad(s16, ((1, 1), (1, 1), (0, 0)), mode="edge")
    back = np.min(
        [np.abs(padr[dy : dy + h, dx : dx + w] - g16).max(2) for dy in range(3) for dx in range(3)],
        axis=0,
    )
    distance = shift_distance(a, b)
    tolerance, _ = Regression(GOLDEN, GOLDEN, "bench").preset_tolerance(preset)
    chosen = compare(a, b, tolerance)
    row = {
        "pixel": float((plain > 8).mean()),  # today's rule (fails above 0.5 %)
        "shift": float((np.maximum(nearest, back) > 8).mean()),  # rendiff, no blends
        "shift_blend": float((distance > 8).mean()),  # rendiff with blends
        "cluster": float(largest_cluster(distance > 8)),
        "lowpass_peak": chosen.lowpass_peak,
        "lowpass_area": chosen.lowpass_fraction,
        "chosen_fails": float(not chosen.passed),
    }
    if flip is not None:
        start = time.perf_counter()
        fmap, mean, _ = flip.evaluate(  # type: ignore[attr-defined]
            b.astype(np.float32) / 255, a.astype(np.float32) / 255, "LDR"
        )
        row["flip_mean"] = float(mean)
        row["flip_area_0.1"] = float((fmap > 0.1).mean())
        row["flip_s"] = time.perf_counter() - start
    start = time.perf_counter()
    compare(a, b, tolerance)
    row["chosen_s"] = time.perf_counter() - start
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--work", type=Path, default=REPO_ROOT / "var" / "bench-compare")
    parser.add_argument("--no-flip", action="store_true")
    parser.add_argument("--render-child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.render_child:
        render_child(args.render_child[0], Path(args.render_child[1]))
        return
    flip = None
    if not args.no_flip:
        try:
            import flip_evaluator as flip  # type: ignore[no-redef]
        except ImportError:
            print("flip-evaluator not installed: ꟻLIP not measured", file=sys.stderr)
    ensure_renders("presets", args.work / "softpipe", "softpipe")
    ensure_renders("mutants", args.work / "mutants", None)
    rows: dict[str, dict[str, dict[str, float]]] = {"softpipe": {}, "mutant": {}}
    pairs = [
        ("softpipe", p.stem, p.stem, p) for p in sorted((args.work / "softpipe").glob("*.png"))
    ]
    pairs += [
        ("mutant", name, preset, args.work / "mutants" / f"{name}.png")
        for name, preset, _ in mutant_presets()
    ]
    for group, name, preset, actual in pairs:
        golden = decode_png((GOLDEN / f"{preset}.png").read_bytes())
        row = candidates(decode_png(actual.read_bytes()), golden, flip, preset)
        rows[group][name] = row
        figures = " ".join(f"{k}={v:.4g}" for k, v in row.items())
        print(f"{group:8} {name:36} {figures}", flush=True)
    print("\ncandidate: worst softpipe figure (must pass) | mutants at or under it (must fail)")
    for key in rows["softpipe"][next(iter(rows["softpipe"]))]:
        if key.endswith("_s"):
            continue
        worst = max(r[key] for r in rows["softpipe"].values())
        caught = [n for n, r in rows["mutant"].items() if r[key] <= worst]
        count = f"{len(caught)} of {len(rows['mutant'])}"
        print(f"  {key:14} {worst:10.4g} | {count}: {', '.join(caught)}")
    (args.work / "figures.json").write_text(json.dumps(rows, indent=1))
    print(f"figures: {args.work / 'figures.json'}")


if __name__ == "__main__":
    main()
