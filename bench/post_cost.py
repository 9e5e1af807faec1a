"""What each post effect costs: the reference scene (bench/reference.py: two-tone cel, 512x512,
4x MSAA, teapot at detail 32) with one post entry, against the same frame with no post; the
stencil path against the same effect over the whole screen for an area of about 10% of the
frame; the blur's neighbour coordinates computed, in varyings, or by textureOffset; and at
CHAIN_SIZE² what contrast → grayscale → sepia adds over the plain frame against what sepia
alone adds, fused into one pass (the default) and unfused (every step kept).

In one process (render + readback, no PNG, no server), after a warm-up that builds every
program and target. Rounds alternate between the cases so that a noisy machine slows all of
them alike; the figure is the median frame time of each, and the effect's cost is that median
minus the no-post median (for the HDR effects, minus the HDR no-post frame's). Each frame is
measured twice: wall time, and the CPU time of the whole process (llvmpipe's rasteriser
threads included), which other processes on a shared machine disturb far less.
Run: .venv/bin/python bench/post_cost.py [--rounds N] [--chain-size 1536] [--only chain]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.reference import (  # noqa: E402
    alternating_rounds,
    in_process_renderer,
    reference_preset,
)
from server.preset import Preset  # noqa: E402

# An area of 10% of the frame: a square of side sqrt(0.1) = 0.316 of the image.
SIDE = 0.1**0.5
AREA = [0.3, 0.3, 0.3 + SIDE, 0.3 + SIDE]
GOAL = 0.50  # the stencil path at most half the full-screen effect's cost
CHAIN = ["contrast", "grayscale", "sepia"]
CHAIN_GOAL = 1.5  # the chain adds at most 1.5x what sepia alone adds


def blur(radius: int, form: str = "separable", neighbours: str = "fragment") -> list[dict]:
    params = {"radius": radius, "form": form, "neighbours": neighbours}
    return [{"technique": "blur", "params": params}]


def stencil(effect: str, **params: object) -> list[dict]:
    area = {"shape": "rect", "rect": AREA, "effect": effect}
    return [{"technique": "stencil", "params": {"areas": [area], **params}}]


# name: (post list, hdr)
EFFECTS: dict[str, tuple[list[dict], str]] = {
    "none": ([], "off"),
    "blur separable r3": (blur(3), "off"),
    "blur single pass r3": (blur(3, "single_pass"), "off"),
    "blur separable r8": (blur(8), "off"),
    "contrast": ([{"technique": "contrast"}], "off"),
    "grayscale": ([{"technique": "grayscale"}], "off"),
    "sepia": ([{"technique": "sepia"}], "off"),
    "ripple (4 passes)": ([{"technique": "ripple"}], "off"),
    "convolution 3x3": ([{"technique": "convolution"}], "off"),
    "convolution 7x7": (
        [{"technique": "convolution", "params": {"kernel": [[1.0] * 7] * 7, "normalise": True}}],
        "off",
    ),
    "dof (max radius 6)": ([{"technique": "dof"}], "off"),
    "none, HDR rgba16f": ([], "rgba16f"),
    "tone_mapping (aces)": ([{"technique": "tone_mapping"}], "rgba16f"),
    "bloom r8 (4 passes)": ([{"technique": "bloom"}], "rgba16f"),
}
# The stencil path against the same effect over the whole screen.
STENCIL: dict[str, tuple[list[dict], list[dict]]] = {
    "blur single pass r3": (stencil("blur", blur_radius=3), blur(3, "single_pass")),
    "blur single pass r8": (stencil("blur", blur_radius=8), blur(8, "single_pass")),
    "sepia": (stencil("sepia"), [{"technique": "sepia"}]),
}
NEIGHBOURS = {
    f"{form} r{r} {n}": blur(r, form, n)
    for form, r in (("separable", 3), ("single_pass", 3), ("single_pass", 7))
    for n in ("fragment", "varyings", "texture_offset")
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--chain-size", type=int, default=1536)
    parser.add_argument("--only", choices=["chain", "stencil"], help="one section only")
    parser.add_argument(
        "--stencil-size", type=int, default=512, help="the stencil cases' size (and --samples)"
    )
    parser.add_argument("--stencil-samples", type=int, default=4)
    args = parser.parse_args()

    from server.render.gl_context import describe

    renderer = in_process_renderer()
    ctx = renderer.ctx

    def make(post: list[dict], hdr: str = "off", size: int = 512, samples: int = 4) -> Preset:
        data = reference_preset(samples)
        data["post"] = post
        data["hdr"] = hdr
        data["size"] = [size, size]
        return Preset.model_validate(data)

    info = describe(ctx)
    print(f"renderer: {info.get('renderer')} | {info.get('version')} | rounds {args.rounds}")
    if args.only in (None, "chain"):
        size = args.chain_size
        chain = make([{"technique": n} for n in CHAIN], size=size)
        cases: dict = {
            "plain": make([], size=size),
            "sepia": make([{"technique": "sepia"}], size=size),
            "chain fused": chain,
            "chain unfused": (chain, CHAIN),
        }
        wall, cpu = alternating_rounds(renderer, cases, args.rounds)
        for label, times in (("wall time", wall), ("process CPU time", cpu)):
            med = {name: statistics.median(values) for name, values in times.items()}
            report_chain(label, size, med)
        report_chain_passes(renderer, cases, args.rounds)
    if args.only == "chain":
        return

    cases = {name: make(post, hdr) for name, (post, hdr) in EFFECTS.items()}
    shape = {"size": args.stencil_size, "samples": args.stencil_samples}
    cases["stencil none"] = make([], **shape)
    for name, (masked, full) in STENCIL.items():
        cases[f"stencil: {name}"] = make(masked, **shape)
        cases[f"full: {name}"] = make(full, **shape)
    if args.only is None:
        for name, post in NEIGHBOURS.items():
            cases[f"neighbours: {name}"] = make(post)
    wall, cpu = alternating_rounds(renderer, cases, args.rounds)
    for label, times in (("wall time", wall), ("process CPU time", cpu)):
        print(f"\n=== {label} ===")
        report({name: statistics.median(values) for name, values in times.items()})


def report_chain(label: str, size: int, med: dict[str, float]) -> None:
    sepia = med["sepia"] - med["plain"]
    print(f"\n=== {label}: {' -> '.join(CHAIN)} at {size}² (plain frame {med['plain']:.1f} ms) ===")
    print(f"sepia alone adds {sepia:.1f} ms")
    for name in ("chain fused", "chain unfused"):
        adds = med[name] - med["plain"]
        verdict = "met" if adds / sepia <= CHAIN_GOAL else "NOT met"
        ratio = adds / sepia
        print(f"{name:14} adds {adds:6.1f} ms = {ratio:4.2f}x sepia (goal {CHAIN_GOAL}x {verdict})")


def report_chain_passes(renderer, cases: dict, rounds: int) -> None:  # noqa: ANN001
    """Where the chain's time goes: each post pass's GPU time (the frame's timer queries, what
    X-Pass-Ms reports), median of ``rounds`` frames of each case in turn."""
    scene = {p["name"] for p in renderer.render(cases["plain"]).passes}  # not post passes
    times: dict[str, dict[str, list[float]]] = {name: {} for name in cases if name != "plain"}
    for _ in range(rounds):
        for name in times:
            preset, keep = cases[name] if isinstance(cases[name], tuple) else (cases[name], ())
            for p in renderer.render(preset, keep=keep).passes:
                if p["name"] not in scene:
                    times[name].setdefault(str(p["name"]), []).append(float(p["ms"] or 0.0))
    print("\n=== the post passes' GPU times (X-Pass-Ms), median ms ===")
    sepia = sum(statistics.median(v) for v in times["sepia"].values())
    for name, passes in times.items():
        each = {k: statistics.median(v) for k, v in passes.items()}
        total = sum(each.values())
        parts = ", ".join(f"{k} {v:.1f}" for k, v in each.items())
        print(f"{name:14} {total:6.1f} ms = {total / sepia:4.2f}x sepia's pass  ({parts})")


def report(med: dict[str, float]) -> None:
    print(f"\n{'effect':24} {'median ms':>10} {'cost ms':>8} {'x frame':>8}")
    for name, (_, hdr) in EFFECTS.items():
        base = med["none" if hdr == "off" else "none, HDR rgba16f"]
        print(f"{name:24} {med[name]:10.1f} {med[name] - base:8.1f} {med[name] / base:8.2f}")

    base = med["stencil none"]
    print(f"\nstencil path, area {SIDE * SIDE:.0%} of the frame, against the whole screen")
    print(f"{'effect':22} {'stencil ms':>10} {'full ms':>8} {'ratio':>6}  goal {GOAL:.0%}")
    for name in STENCIL:
        s = med[f"stencil: {name}"] - base
        f = med[f"full: {name}"] - base
        verdict = "met" if s / f < GOAL else "NOT met"
        print(f"{name:22} {s:10.1f} {f:8.1f} {s / f:6.0%}  {verdict}")

    base = med["none"]
    print("\nblur neighbours: cost over the no-post frame, ms")
    print(f"{'kernel':18} {'fragment':>9} {'varyings':>9} {'texOffset':>10}")
    for form, r in (("separable", 3), ("single_pass", 3), ("single_pass", 7)):
        if f"neighbours: {form} r{r} fragment" not in med:
            return
        row = [med[f"neighbours: {form} r{r} {n}"] - base for n in NEIGHBOURS_KINDS]
        print(f"{form + ' r' + str(r):18} {row[0]:9.1f} {row[1]:9.1f} {row[2]:10.1f}")


NEIGHBOURS_KINDS = ("fragment", "varyings", "texture_offset")

if __name__ == "__main__":
    main()
