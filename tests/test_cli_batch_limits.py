"""The command line's batch commands fail early and cleanly and leave nothing half-written:
arguments and the output location are checked before anything renders (the progress bar
never starts), the caps are refused at once, each error is one line with a non-zero exit and
no traceback, and a batch's outputs appear together or not at all."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from .conftest import PRESETS
from .test_cli import toonlab

RIPPLE = PRESETS / "post-ripple-artefact.json"
TEAPOT = PRESETS / "cel-two-tone-teapot.json"


def refused(done, *words: str) -> str:
    """The one-line refusal of a command that rendered nothing."""
    assert done.returncode == 2, done.stdout + done.stderr
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert "done," not in done.stderr  # the progress bar: no job ran
    assert all(w in lines[0] for w in words), lines[0]
    return lines[0]


@pytest.mark.parametrize("fps", ["nan", "inf", "-inf", "1e-300", "0", "1e9"])
def test_an_unusable_fps_is_refused_before_rendering(tmp_path, fps):
    out = tmp_path / "a.webp"
    done = toonlab(
        "render", str(RIPPLE), "--size", "32x32", "--frames", "3", f"--fps={fps}", "-o", str(out)
    )
    refused(done, "--fps")
    assert not out.exists()


def test_the_frame_caps_are_refused_at_once(tmp_path):
    out = str(tmp_path / "a.gif")
    refused(toonlab("render", str(RIPPLE), "--frames", "1000000", "-o", out), "--frames", "1000")
    # Within the frame count, past the pixels: 1000 frames of 512x512.
    refused(toonlab("render", str(RIPPLE), "--frames", "1000", "-o", out), "M pixels")
    refused(
        toonlab("render", str(RIPPLE), "--time", "nan", "-o", str(tmp_path / "t.png")), "--time"
    )


def test_an_output_under_a_regular_file_is_refused_before_rendering(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    for args in (
        ["--frames", "3", "-o", str(blocker / "x.webp")],
        ["--frames", "3", "-o", f"{blocker}/frames/"],
        ["-o", str(blocker / "x.png")],
    ):
        refused(toonlab("render", str(RIPPLE), "--size", "32x32", *args), "cannot write")
    done = toonlab(
        "sweep", str(TEAPOT), "--size", "32x32", "--param", "material.params.threshold=0.3:0.7:2",
        "-o", str(blocker / "sw"),
    )  # fmt: skip
    refused(done, "cannot write")
    assert blocker.read_text() == ""


def test_a_folder_that_cannot_take_files_is_refused_before_rendering(tmp_path):
    if os.geteuid() == 0:  # root writes through permissions; /sys takes no new files
        folder = Path("/sys/toonlab-test")
    else:
        folder = tmp_path / "locked"
        folder.mkdir(mode=0o500)
    done = toonlab(
        "render", str(RIPPLE), "--size", "32x32", "--frames", "2", "-o", f"{folder}/a.gif"
    )
    refused(done, "cannot write")


def test_a_frames_folder_with_a_frame_name_taken_is_refused_and_left_as_it_was(tmp_path):
    folder = tmp_path / "frames"
    (folder / "frame-0002.png" / "inside").mkdir(parents=True)
    done = toonlab("render", str(RIPPLE), "--size", "32x32", "--frames", "4", "-o", f"{folder}/")
    refused(done, "frame-0002.png")
    assert sorted(p.name for p in folder.iterdir()) == ["frame-0002.png"]


def test_frames_are_written_together_into_a_new_folder(tmp_path):
    folder = tmp_path / "new" / "frames"
    done = toonlab("render", str(RIPPLE), "--size", "24x24", "--frames", "3", "-o", f"{folder}/")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in folder.iterdir()) == [f"frame-000{k}.png" for k in range(3)]


def test_a_sweep_past_the_cell_cap_is_refused_before_building_cells(tmp_path):
    done = toonlab(
        "sweep", str(TEAPOT), "--param", "material.params.threshold=0:1:1000",
        "--param", "material.params.highlight_threshold=0:1:1000", "-o", str(tmp_path / "s"),
    )  # fmt: skip
    refused(done, "1000000 cells", "1024")
    done = toonlab(
        "sweep", str(TEAPOT), "--size", "1024x1024", "--param", "material.params.threshold=0:1:10",
        "--param", "material.params.highlight_threshold=0:1:10", "-o", str(tmp_path / "s"),
    )  # fmt: skip
    refused(done, "M pixels")
    assert not (tmp_path / "s").exists()


def test_a_sweep_of_overlapping_axes_names_the_axis_in_one_line(tmp_path):
    done = toonlab(
        "sweep", str(TEAPOT), "--size", "32x32",
        "--entries", 'material=[{"technique": "cel"}, {"technique": "gooch"}]',
        "--param", "material.params.threshold=[0.3, 0.6]", "-o", str(tmp_path / "s"),
    )  # fmt: skip
    refused(done, "material = gooch", "threshold")
    assert not (tmp_path / "s").exists()


def test_a_sweep_with_a_bad_target_is_refused_before_rendering(tmp_path):
    done = toonlab(
        "sweep", str(TEAPOT), "--size", "32x32", "--param", "material.params.threshold=[0.5]",
        "--target", "nope", "-o", str(tmp_path / "s"),
    )  # fmt: skip
    refused(done, "unknown target")


def test_staged_files_appear_together_or_not_at_all(tmp_path):
    from server.atomic import StagedFiles

    out = tmp_path / "out"
    staged = StagedFiles()
    staged.add(out / "a.png", b"a")
    staged.add(out / "cells" / "b.png", b"b")
    assert not (out / "a.png").exists()  # only hidden temp files so far
    staged.commit()
    assert (out / "a.png").read_bytes() == b"a" and (out / "cells" / "b.png").read_bytes() == b"b"
    assert sorted(p.name for p in out.iterdir()) == ["a.png", "cells"]

    fresh = tmp_path / "fresh"
    staged = StagedFiles()
    staged.add(fresh / "a.png", b"a")
    staged.add(fresh / "sub" / "b.png", b"b")
    staged.discard()  # a batch that failed: nothing of it, not even the folders it made
    assert not fresh.exists()

    (out / "c.png").mkdir()  # a folder in the way of the second file
    staged = StagedFiles()
    staged.add(out / "new.png", b"n")
    staged.add(out / "c.png", b"c")
    with pytest.raises(IsADirectoryError):
        staged.commit()
    assert sorted(p.name for p in out.iterdir()) == ["a.png", "c.png", "cells"]


def test_check_writable_tries_for_real_and_leaves_nothing(tmp_path):
    from server.atomic import check_writable

    check_writable(tmp_path / "a" / "b")
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "file").write_text("")
    with pytest.raises(NotADirectoryError):
        check_writable(tmp_path / "file" / "sub")
