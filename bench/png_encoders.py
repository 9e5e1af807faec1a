"""PNG encoders on the presets' frames: time, size, and the pixels after decoding.

The frames are the presets' goldens (tests/golden/*.png, decoded: what the worker renders, at
each preset's size), so no GL is needed. Each candidate encodes every frame; its best of
``--reps`` is its time on that frame. Printed: the sum over the frames and its ratio to Pillow
at level 1 (the old worker encoder), the median of the per-frame ratios, total size and its
ratio, whether every frame decodes (Pillow) to the same pixels, and the default preset's frame
alone (median of 30).

Candidates that are not dependencies of the project are tried when they import (install them
into the environment to compare: ``pip install fpng imagecodecs zlib-ng``); the encoder kept is
``encode_frame`` (server/render/png.py). Run: .venv/bin/python bench/png_encoders.py [--reps N]
"""

from __future__ import annotations

import argparse
import io
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server.render.png import assemble_png, decode_png, encode_frame, encode_png  # noqa: E402

Encoder = Callable[[np.ndarray], bytes]


def candidates() -> dict[str, Encoder]:
    found: dict[str, Encoder] = {
        "Pillow level 1 (old)": lambda a: encode_png(a, 1),
        "Pillow level 0": lambda a: encode_png(a, 0),
        "encode_frame (ISA-L 1)": encode_frame,
        "encode_frame (ISA-L 0)": lambda a: encode_frame(a, 0),
    }
    try:
        import fpng

        found["fpng"] = fpng.from_ndarray
    except ImportError:
        pass
    try:
        import imagecodecs as ic

        # OpenCV's fast settings, as imagecodecs' own note gives them: RLE, Sub filter
        found["imagecodecs libpng (l1 RLE Sub)"] = lambda a: ic.png_encode(
            a, level=1, strategy=3, filter=16
        )
        found["imagecodecs libspng (l1)"] = lambda a: ic.spng_encode(a, level=1)
        found["rows + libdeflate 1"] = lambda a: assemble_png(
            a, lambda r: ic.deflate_encode(r, level=1)
        )
    except ImportError:
        pass
    try:
        from zlib_ng import zlib_ng

        found["rows + zlib-ng 1"] = lambda a: assemble_png(a, lambda r: zlib_ng.compress(r, 1))
    except ImportError:
        pass
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--reps", type=int, default=5, help="encodes a frame, best kept")
    args = parser.parse_args()
    frames = {
        p.stem: decode_png(p.read_bytes()) for p in sorted((ROOT / "tests/golden").glob("*.png"))
    }
    found = candidates()
    times: dict[str, list[float]] = {k: [] for k in found}
    sizes: dict[str, list[int]] = {k: [] for k in found}
    same = dict.fromkeys(found, True)
    for pixels in frames.values():
        for name, encode in found.items():
            data = encode(pixels)
            with Image.open(io.BytesIO(data)) as img:
                same[name] &= np.array_equal(np.asarray(img.convert("RGB")), pixels)
            best = float("inf")
            for _ in range(args.reps):
                start = time.perf_counter()
                encode(pixels)
                best = min(best, time.perf_counter() - start)
            times[name].append(best * 1000)
            sizes[name].append(len(data))
    base = "Pillow level 1 (old)"
    print(f"{len(frames)} frames (the goldens), best of {args.reps}")
    print("| encoder | sum ms | ratio | median ratio | KiB | size ratio | same pixels |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name in found:
        ratios = [a / b for a, b in zip(times[name], times[base], strict=True)]
        print(
            f"| {name} | {sum(times[name]):.1f} | {sum(times[name]) / sum(times[base]):.3f} | "
            f"{statistics.median(ratios):.3f} | {sum(sizes[name]) / 1024:.0f} | "
            f"{sum(sizes[name]) / sum(sizes[base]):.2f} | {same[name]} |"
        )
    pixels = frames["cel-two-tone-teapot"]
    print("the default preset's frame (cel-two-tone-teapot, 512²), median of 30:")
    for name, encode in found.items():
        spent = []
        for _ in range(30):
            start = time.perf_counter()
            data = encode(pixels)
            spent.append((time.perf_counter() - start) * 1000)
        print(f"  {name:34} {statistics.median(spent):6.2f} ms  {len(data) / 1024:6.1f} KiB")


if __name__ == "__main__":
    main()
