"""Animation out: N frames at F fps (frame k at time k/F) as jobs, written as an animated WebP,
GIF or APNG (Pillow writes all three) or as a folder of numbered PNGs."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from PIL import Image

from .jobs import Job, Result, render_request

# The file suffix and Pillow's format name; a folder (a path ending in '/', or an existing
# directory) gets frame-0000.png, frame-0001.png, ...
FORMATS = {".webp": "WEBP", ".gif": "GIF", ".apng": "PNG", ".png": "PNG"}


def frame_jobs(
    preset: dict[str, Any], frames: int, fps: float, target: str = "final", start: float = 0.0
) -> list[Job]:
    return [
        Job(k, f"frame {k}", render_request(preset, target, start + k / fps)) for k in range(frames)
    ]


def is_folder(output: str) -> bool:
    return output.endswith(("/", "\\")) or Path(output).is_dir()


def output_format(output: str) -> str | None:
    """Pillow's format for an output path, "DIR" for a folder, None for a suffix we cannot write."""
    if is_folder(output):
        return "DIR"
    return FORMATS.get(Path(output).suffix.lower())


def write_animation(results: list[Result], output: str, fps: float) -> list[Path]:
    """Write the frames (all succeeded, in order); returns the files written."""
    pngs = [r.png for r in sorted(results, key=lambda r: r.index) if r.png is not None]
    fmt = output_format(output)
    if fmt == "DIR":
        folder = Path(output)
        folder.mkdir(parents=True, exist_ok=True)
        paths = [folder / f"frame-{k:04d}.png" for k in range(len(pngs))]
        for path, png in zip(paths, pngs, strict=True):
            path.write_bytes(png)
        return paths
    if fmt is None:
        raise ValueError(f"cannot write {output}: use .webp, .gif, .apng or a folder ending in /")
    images = [Image.open(io.BytesIO(png)).convert("RGB") for png in pngs]
    duration = round(1000.0 / fps)  # ms per frame (GIF keeps it in 10 ms steps)
    options: dict[str, Any] = {"save_all": True, "append_images": images[1:], "loop": 0}
    options["duration"] = duration
    if fmt == "WEBP":
        options["lossless"] = True  # shared renders should look like the renders
    path = Path(output)
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, format=fmt, **options)
    return [path]
