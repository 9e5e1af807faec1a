"""Animation out: N frames at F fps (frame k at time k/F) as jobs, written as an animated WebP,
GIF or APNG (Pillow writes all three), as a folder of numbered PNGs, or as a numbered sequence
in the still format its suffix names (``DIR/ripple-%04d.jpg``: PNG, JPEG, WebP, TIFF).

Bounded, as the API bounds a request: every frame's PNG is held until the end (a failed frame
means nothing is written) and Pillow holds the decoded frames of GIF, APNG and WebP while it
writes them, so the frame count and the frames' pixels together are capped. Outputs are written
atomically: an animation under a temp name renamed at the end, a folder's frames staged and
renamed together (server/atomic.py).
"""

from __future__ import annotations

import io
import math
import re
from pathlib import Path
from typing import Any

from PIL import Image

from ..atomic import StagedFiles, replacing
from ..render.image_format_names import EIGHT_BIT_FORMATS, SUFFIXES
from ..render.image_formats import encode_8bit
from ..render.png import decode_png
from ..render_limits import MAX_TIME_S
from ..worker.protocol import render_job
from .jobs import Job, Result

MAX_FRAMES = 1000
MAX_FRAME_PIXELS = 128 * 2**20  # frames x width x height: 512 frames of 512x512
# GIF and APNG keep a frame's duration in 16 bits; with MAX_FRAMES the last frame's time stays
# far below MAX_TIME_S.
MIN_FPS, MAX_FPS = 0.1, 1000.0

# The file suffix and Pillow's format name; a folder (a path ending in '/', or an existing
# directory) gets frame-0000.png, frame-0001.png, ...
FORMATS = {".webp": "WEBP", ".gif": "GIF", ".apng": "PNG", ".png": "PNG"}
# A numbered sequence: a file name with one printf number, as ffmpeg and Blender take them
# (frame-%04d.jpg), its suffix a still format; a folder ending in '/' is DIR/frame-%04d.png.
NUMBER_RE = re.compile(r"%(?:0[1-9])?d")
FOLDER_PATTERN = "frame-%04d.png"
SEQUENCE_SUFFIXES = {s: f for s, f in SUFFIXES.items() if f == "png" or f in EIGHT_BIT_FORMATS}
FORMATS_TEXT = (
    "use .webp, .gif, .apng, a folder ending in / or a numbered sequence DIR/NAME-%04d with "
    + ", ".join(SEQUENCE_SUFFIXES)
)


def frame_jobs(
    preset: dict[str, Any], frames: int, fps: float, target: str = "final", start: float = 0.0
) -> list[Job]:
    return [
        Job(k, f"frame {k}", render_job(preset, target, start + k / fps)) for k in range(frames)
    ]


def check_time(seconds: float) -> str | None:
    """What is wrong with a ``--time``, in one line; None when it is usable."""
    if not (math.isfinite(seconds) and 0.0 <= seconds <= MAX_TIME_S):
        return f"--time must be seconds within 0..{MAX_TIME_S:g}, not {seconds:g}"
    return None


def check_frames(frames: int, fps: float, width: int, height: int) -> str | None:
    """What is wrong with an animation's numbers, in one line; None when they are usable."""
    if not 1 <= frames <= MAX_FRAMES:
        return f"--frames must be within 1..{MAX_FRAMES}, not {frames}"
    if not (math.isfinite(fps) and MIN_FPS <= fps <= MAX_FPS):
        return f"--fps must be a number within {MIN_FPS:g}..{MAX_FPS:g}, not {fps:g}"
    if frames * width * height > MAX_FRAME_PIXELS:
        return (
            f"{frames} frames of {width}x{height} are more than {MAX_FRAME_PIXELS // 2**20} M "
            "pixels in all: fewer frames or a smaller --size"
        )
    return None


def frame_names(frames: int, pattern: str = FOLDER_PATTERN) -> list[str]:
    return [pattern % k for k in range(frames)]


def is_folder(output: str) -> bool:
    return output.endswith(("/", "\\")) or Path(output).is_dir()


def is_sequence(output: str) -> bool:
    """A numbered sequence's pattern: one printf number in the file name, no other '%'."""
    name = Path(output).name
    return name.count("%") == 1 and NUMBER_RE.search(name) is not None


def frames_folder(output: str) -> tuple[Path, str]:
    """The folder and the name pattern of a "DIR" output (a folder, or a sequence)."""
    if is_folder(output):
        return Path(output), FOLDER_PATTERN
    return Path(output).parent, Path(output).name


def sequence_format(output: str) -> str | None:
    """The still format of a "DIR" output's frames (png for a folder), None if not one."""
    if is_folder(output):
        return "png"
    return SEQUENCE_SUFFIXES.get(Path(output).suffix.lower()) if is_sequence(output) else None


def output_format(output: str) -> str | None:
    """Pillow's format for an output path, "DIR" for a folder or a numbered sequence, None for
    a suffix we cannot write."""
    if sequence_format(output) is not None:
        return "DIR"
    if is_sequence(output):
        return None
    return FORMATS.get(Path(output).suffix.lower())


def write_animation(
    results: list[Result], output: str, fps: float, quality: int | None = None
) -> list[Path]:
    """Write the frames (all succeeded, in order) atomically; returns the files written.
    ``quality``: a JPEG or WebP sequence's (render/image_formats.py)."""
    pngs = [r.png for r in sorted(results, key=lambda r: r.index) if r.png is not None]
    fmt = output_format(output)
    if fmt == "DIR":
        folder, pattern = frames_folder(output)
        still = sequence_format(output)
        staged = StagedFiles()
        paths = [folder / name for name in frame_names(len(pngs), pattern)]
        try:
            for path, png in zip(paths, pngs, strict=True):
                # The frame's 8-bit pixels in the sequence's format (a PNG as it came).
                data = png if still == "png" else encode_8bit(decode_png(png), still, quality)
                staged.add(path, data)
            staged.commit()
        except BaseException:
            staged.discard()
            raise
        return paths
    if fmt is None:
        raise ValueError(f"cannot write {output}: {FORMATS_TEXT}")
    # A list, not a generator: Pillow's APNG writer walks the frames twice.
    images = [Image.open(io.BytesIO(png)).convert("RGB") for png in pngs]
    duration = round(1000.0 / fps)  # ms per frame (GIF keeps it in 10 ms steps)
    options: dict[str, Any] = {"save_all": True, "append_images": images[1:], "loop": 0}
    options["duration"] = duration
    if fmt == "WEBP":
        options["lossless"] = True  # shared renders should look like the renders
    path = Path(output)
    with replacing(path) as f:
        images[0].save(f, format=fmt, **options)
    return [path]
