"""Animation out: `toonlab render --frames N --fps F -o out.webp|gif|apng|DIR/`."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from server.render.png import decode_png

from .conftest import PRESETS
from .test_cli import toonlab

RIPPLE = PRESETS / "post-ripple-artefact.json"  # animated by u_time
STATIC = PRESETS / "cel-two-tone-teapot.json"


def frames_of(path) -> list[tuple[np.ndarray, int]]:
    """Each frame's pixels and duration (ms) as Pillow reads them back."""
    im = Image.open(path)
    out = []
    for k in range(im.n_frames):
        im.seek(k)
        im.load()
        out.append((np.asarray(im.convert("RGB")), im.info["duration"]))
    return out


@pytest.mark.parametrize(("suffix", "fmt"), [(".webp", "WEBP"), (".gif", "GIF"), (".apng", "PNG")])
def test_frames_and_durations_read_back(tmp_path, suffix, fmt):
    out = tmp_path / f"ripple{suffix}"
    done = toonlab(
        "render", str(RIPPLE), "--size", "48x48", "--frames", "4", "--fps", "10", "-o", str(out)
    )
    assert done.returncode == 0, done.stderr
    assert Image.open(out).format == fmt
    frames = frames_of(out)
    assert len(frames) == 4
    assert [d for _, d in frames] == [100, 100, 100, 100]  # 1000 / 10 fps
    assert all(f.shape == (48, 48, 3) for f, _ in frames)
    # The bar: jobs done, failed and the rate, on stderr.
    assert "4/4 done, 0 failed" in done.stderr and "/s" in done.stderr


def test_a_folder_gets_numbered_pngs_animated_frames_differ_static_ones_do_not(tmp_path):
    moving = tmp_path / "moving"
    done = toonlab(
        "render", str(RIPPLE), "--size", "48x48", "--frames", "3", "--fps", "8",
        "-o", f"{moving}/",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in moving.iterdir())
    assert names == ["frame-0000.png", "frame-0001.png", "frame-0002.png"]
    ripple = [decode_png((moving / n).read_bytes()) for n in names]
    assert not np.array_equal(ripple[0], ripple[1]) and not np.array_equal(ripple[1], ripple[2])

    still = tmp_path / "still"
    done = toonlab(
        "render", str(STATIC), "--size", "48x48", "--frames", "3", "--fps", "8", "-o", f"{still}/"
    )
    assert done.returncode == 0, done.stderr
    teapot = [p.read_bytes() for p in sorted(still.iterdir())]
    assert len(teapot) == 3 and teapot[0] == teapot[1] == teapot[2]


def test_frame_k_is_the_render_at_time_k_over_fps(tmp_path):
    """The third frame at 8 fps is the single render at t = 0.25 s."""
    folder = tmp_path / "f"
    assert (
        toonlab(
            "render",
            str(RIPPLE),
            "--size",
            "40x40",
            "--frames",
            "3",
            "--fps",
            "8",
            "-o",
            f"{folder}/",
        ).returncode
        == 0
    )
    single = tmp_path / "t.png"
    done = toonlab("render", str(RIPPLE), "--size", "40x40", "--time", "0.25", "-o", str(single))
    assert done.returncode == 0, done.stderr
    assert (folder / "frame-0002.png").read_bytes() == single.read_bytes()


def test_bad_animation_options(tmp_path):
    bad = toonlab("render", str(RIPPLE), "--frames", "2", "-o", str(tmp_path / "x.mp4"))
    assert bad.returncode == 2 and ".webp, .gif, .apng" in bad.stderr
    bad = toonlab("render", str(RIPPLE), "--frames", "0", "-o", str(tmp_path / "x.gif"))
    assert bad.returncode == 2 and "--frames" in bad.stderr
