"""Regress's approved baselines, per-preset tolerances, batch deadline and exit statuses:
regression on drawn images, and `toonlab regress` end to end."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from server.batch.jobs import Result
from server.config import REPO_ROOT
from server.preset_store import PresetStore
from server.regress import Outcome, Regression, check_family, renderer_family, write_junit
from server.render.png import encode_png

from .conftest import PRESETS

NAME = "cel-two-tone-teapot"
LLVMPIPE = "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 22.3.6"
GPU = "NVIDIA GeForce RTX 4090/PCIe/SSE2 | 4.6.0 NVIDIA 550.54"


def image(value: int, band: int = 0) -> bytes:
    img = np.full((64, 64, 3), 90, np.uint8)
    img[:, 20 + band : 44 + band] = value  # a bar, its edges at 20 and 44
    return encode_png(img)


@pytest.fixture
def preset():
    return PresetStore(PRESETS).load(NAME)


def files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())} if folder.exists() else {}


def test_another_familys_baseline_is_added_only_on_update_and_then_matches(preset, tmp_path):
    golden_dir = tmp_path / "golden"
    regression = Regression(golden_dir, tmp_path / "report", LLVMPIPE)
    assert regression.check(preset, lambda _p: image(200), update=True).status == "updated"
    golden = (golden_dir / f"{NAME}.png").read_bytes()
    gpu = Regression(golden_dir, tmp_path / "report", GPU)
    before = files(golden_dir)
    failed = gpu.check(preset, lambda _p: image(200, band=6))  # the bar 6 px over: real
    assert failed.status == "failed" and failed.baseline == NAME
    assert files(golden_dir) == before  # a plain run approves nothing
    added = gpu.check(preset, lambda _p: image(200, band=6), update=True, add_baseline="nvidia")
    assert added.status == "added" and added.baseline == f"{NAME}@nvidia"
    assert (golden_dir / f"{NAME}.png").read_bytes() == golden  # the golden stays
    made = json.loads((golden_dir / "renderers.json").read_text())
    assert made == {NAME: LLVMPIPE, f"{NAME}@nvidia": GPU}
    again = Regression(golden_dir, tmp_path / "report", GPU)
    matched = again.check(preset, lambda _p: image(200, band=6))
    assert matched.status == "passed" and matched.baseline == f"{NAME}@nvidia"
    assert "matches cel-two-tone-teapot@nvidia (one of 2 baselines)" in matched.message
    assert matched.golden_renderer == GPU and matched.baselines == [NAME, f"{NAME}@nvidia"]
    original = again.check(preset, lambda _p: image(200))
    assert original.status == "passed" and original.baseline == NAME
    # Where one already matches, --add-baseline adds nothing.
    same = again.check(preset, lambda _p: image(200), update=True, add_baseline="other")
    assert same.status == "passed" and "no baseline added" in same.message
    assert not (golden_dir / f"{NAME}@other.png").exists()


def test_a_preset_tolerance_needs_its_reason_and_applies(preset, tmp_path):
    golden_dir = tmp_path / "golden"
    regression = Regression(golden_dir, tmp_path / "report", LLVMPIPE)
    regression.check(preset, lambda _p: image(200), update=True)
    lighter = lambda _p: image(212)  # noqa: E731 - the bar 12 levels lighter
    assert regression.check(preset, lighter).status == "failed"
    tolerance_file = golden_dir / f"{NAME}.tolerance.json"
    tolerance_file.write_text(json.dumps({"tolerance": {"channel": 16, "lowpass_area": 1}}))
    outcome = regression.check(preset, lighter)
    assert outcome.status == "error" and f"{NAME}.tolerance.json" in outcome.message
    assert "reason" in outcome.message
    reason = "the bar's tone is free to vary"
    tolerance_file.write_text(
        json.dumps({"reason": reason, "tolerance": {"channel": 16, "lowpass_peak": 20}})
    )
    assert regression.check(preset, lighter).status == "failed"  # 37 % of the frame moved
    doc = {"reason": reason, "tolerance": {"channel": 16, "lowpass_area": 1, "lowpass_peak": 20}}
    tolerance_file.write_text(json.dumps(doc))
    outcome = regression.check(preset, lighter)
    assert outcome.status == "passed" and outcome.tolerance_reason == reason
    tolerance_file.write_text(json.dumps({"reason": reason, "tolerance": {"chanel": 16}}))
    outcome = regression.check(preset, lighter)
    assert outcome.status == "error" and "unknown tolerance 'chanel'" in outcome.message


def test_a_tolerance_file_that_cannot_be_used_is_an_error_naming_it(preset, tmp_path):
    golden_dir = tmp_path / "golden"
    regression = Regression(golden_dir, tmp_path / "report", LLVMPIPE)
    regression.check(preset, lambda _p: image(200), update=True)
    tolerance_file = golden_dir / f"{NAME}.tolerance.json"
    reason = "the bar's tone is free to vary"
    for body, words in (
        (json.dumps({"reason": reason, "tolerance": {"channel": 8.7}}), "channel"),
        (json.dumps({"reason": reason, "tolerance": {"max_cluster": 10.5}}), "max_cluster"),
        ('{"reason": "r", "tolerance": {"channel": Infinity}}', "finite"),
        (b"\xff\xfe{", "utf-8"),
    ):
        if isinstance(body, bytes):
            tolerance_file.write_bytes(body)
        else:
            tolerance_file.write_text(body)
        outcome = regression.check(preset, lambda _p: image(200))
        assert outcome.status == "error", (body, outcome)
        assert outcome.message.startswith(f"tolerance: {NAME}.tolerance.json: ")
        assert words in outcome.message


def test_a_job_past_the_batch_deadline_is_slow_not_failed(preset, tmp_path):
    regression = Regression(tmp_path / "golden", tmp_path / "report", LLVMPIPE)
    late = Result(0, NAME, 504, kind="timeout", message="the render took longer than 120 s")
    outcome = regression.check(preset, lambda _p: b"", made=late)
    assert outcome.status == "slow" and "too slow for this renderer" in outcome.message
    write_junit([outcome, Outcome("b", "failed", "x", 0.1)], tmp_path / "junit.xml")
    suite = ET.parse(tmp_path / "junit.xml").getroot()
    assert suite.get("failures") == "1" and suite.get("errors") == "0"
    assert suite.find("testcase[@name='cel-two-tone-teapot']/skipped") is not None


def test_renderer_families():
    assert renderer_family(LLVMPIPE) == "llvmpipe"
    assert renderer_family("softpipe | 3.3 (Core Profile) Mesa 22.3.6") == "softpipe"
    assert renderer_family(GPU) == "nvidia"
    assert renderer_family("AMD Radeon RX 7900 XTX (radeonsi, navi31)") == "amd"
    assert check_family("nvidia") is None and check_family("Nvidia") is not None
    assert check_family("../x") is not None and check_family("") is not None
    assert check_family("nvidia\n") is not None and check_family("a" * 41) is not None


def _cli(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "server.cli", *args],
        env={**os.environ, **env},
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )


def _toonlab(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return _cli(env, "regress", *args)


def test_regress_options_are_checked_before_anything_renders(tmp_path):
    env = {"TOONLAB_GOLDEN_DIR": str(tmp_path / "golden")}
    done = _toonlab(env, "--add-baseline", "nvidia")
    assert done.returncode == 2 and "--update" in done.stderr
    done = _toonlab(env, "--update", "--add-baseline", "NVidia/x")
    assert done.returncode == 2 and "baseline family" in done.stderr
    assert not (tmp_path / "golden").exists()


def test_the_command_adds_a_baseline_and_passes_on_it(tmp_path):
    presets = tmp_path / "presets"
    presets.mkdir()
    store = PresetStore(presets)
    small = PresetStore(PRESETS).load(NAME).model_copy(update={"size": (96, 96)})
    moved = small.model_copy(deep=True)
    moved.material.params.threshold = 0.6
    store.save(moved)
    golden_dir = tmp_path / "golden"
    env = {"TOONLAB_PRESETS_DIR": str(presets), "TOONLAB_GOLDEN_DIR": str(golden_dir)}
    report = ["--report", str(tmp_path / "report")]
    assert _toonlab(env, "--update", *report).returncode == 0
    golden = (golden_dir / f"{NAME}.png").read_bytes()
    store.save(small)  # now the image differs from the golden, as another family's would
    assert _toonlab(env, *report).returncode == 1
    added = _toonlab(env, "--update", "--add-baseline", "family-b", *report)
    assert added.returncode == 0, added.stdout + added.stderr
    assert "1 baselines added for family-b" in added.stdout
    assert (golden_dir / f"{NAME}.png").read_bytes() == golden
    assert (golden_dir / f"{NAME}@family-b.png").is_file()
    record = tmp_path / "record.json"
    done = _toonlab(env, *report, "--json", str(record))
    assert done.returncode == 0, done.stdout
    [entry] = json.loads(record.read_text())["presets"]
    assert (entry["status"], entry["baseline"]) == ("passed", f"{NAME}@family-b")
    assert f"{NAME}@family-b" in done.stdout


def test_a_preset_past_the_batch_deadline_exits_3(tmp_path):
    env = {
        "TOONLAB_BATCH_DEADLINE_S": "0.05",
        "TOONLAB_WARM_PRESET": "",
        "TOONLAB_GOLDEN_DIR": str(REPO_ROOT / "tests" / "golden"),
    }
    done = _toonlab(env, "--preset", "post-dof-teapot", "--report", str(tmp_path / "r"))
    assert done.returncode == 3, done.stdout + done.stderr
    assert "regress: 0 passed, 0 failed" in done.stdout
    assert "1 of 1 presets too slow for this renderer" in done.stdout
    assert "TOONLAB_BATCH_DEADLINE_S): post-dof-teapot" in done.stdout


def test_update_counts_only_the_goldens_it_wrote(tmp_path):
    golden_dir = tmp_path / "golden"
    env = {
        "TOONLAB_BATCH_DEADLINE_S": "0.05",
        "TOONLAB_WARM_PRESET": "",
        "TOONLAB_GOLDEN_DIR": str(golden_dir),
    }
    done = _toonlab(env, "--update", "--preset", "post-dof-teapot", "--report", str(tmp_path))
    assert done.returncode == 3, done.stdout + done.stderr
    assert "0 of 1 goldens written by " in done.stdout, done.stdout
    assert not golden_dir.exists()


def test_sweep_frames_and_regress_get_the_batch_deadline(tmp_path):
    import argparse

    from server.cli import _backend

    from .conftest import make_settings

    settings = make_settings(tmp_path, batch_deadline_s=77.0, warm_preset="")
    backend = _backend(argparse.Namespace(backend="local"), settings)
    try:
        assert backend.deadline == backend.pool.deadline == 77.0
        assert settings.job_deadline_s != 77.0
    finally:
        backend.close()


def test_frames_and_sweep_past_the_batch_deadline_exit_3(tmp_path):
    """Every job of a fresh worker compiles its programs first: far past 20 ms."""
    env = {"TOONLAB_BATCH_DEADLINE_S": "0.02", "TOONLAB_WARM_PRESET": ""}
    preset = str(PRESETS / "post-dof-teapot.json")
    out = tmp_path / "dof.webp"
    frames = _cli(env, "render", preset, "--frames", "2", "-o", str(out))
    assert frames.returncode == 3, frames.stdout + frames.stderr
    assert "2 of 2 frames too slow for this renderer" in frames.stderr
    assert "TOONLAB_BATCH_DEADLINE_S" in frames.stderr and not out.exists()
    sweep_dir = tmp_path / "sheet"
    args = ["sweep", preset, "--param", "post.0.params.aperture=[10,14]", "-o", str(sweep_dir)]
    sweep = _cli(env, *args)
    assert sweep.returncode == 3, sweep.stdout + sweep.stderr
    assert "(0 failed, 2 too slow for this renderer)" in sweep.stdout
    cells = json.loads((sweep_dir / "index.json").read_text())["cells"]
    assert [c["status"] for c in cells] == [504, 504]


@pytest.fixture
def write_limit():
    """Files may grow to ``limit(n)`` bytes: a write past it writes what fits and fails (EFBIG),
    as a write on a disk that fills up meanwhile does. The limit is lifted afterwards."""
    import resource
    import signal

    old = resource.getrlimit(resource.RLIMIT_FSIZE)
    old_handler = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    yield lambda n: resource.setrlimit(resource.RLIMIT_FSIZE, (n, old[1]))
    resource.setrlimit(resource.RLIMIT_FSIZE, old)
    signal.signal(signal.SIGXFSZ, old_handler)


def test_a_golden_that_cannot_be_written_whole_leaves_the_approved_ones_as_they_were(
    preset, tmp_path, write_limit
):
    golden_dir = tmp_path / "golden"
    regression = Regression(golden_dir, tmp_path / "report", LLVMPIPE)
    regression.check(preset, lambda _p: image(200), update=True)
    # renderers.json as the project's is: long, past what fits.
    many = {f"preset-{i}": LLVMPIPE for i in range(40)}
    (golden_dir / "renderers.json").write_text(json.dumps({NAME: LLVMPIPE, **many}))
    before = files(golden_dir)
    noise = encode_png(np.random.default_rng(1).integers(0, 256, (64, 64, 3), np.uint8))
    small = image(120)
    record = len((golden_dir / "renderers.json").read_bytes())
    assert len(small) < 1000 < record and len(noise) > 2000
    # The new golden past the limit; then a golden that fits and the record that does not.
    for png, limit in ((noise, 2000), (small, 1000)):
        write_limit(limit)
        with pytest.raises(OSError):
            Regression(golden_dir, tmp_path / "report", GPU).check(
                preset, lambda _p, b=png: b, update=True
            )
        write_limit(1 << 30)
        assert files(golden_dir) == before  # neither torn nor one without the other
    again = Regression(golden_dir, tmp_path / "report", LLVMPIPE)  # renderers.json reads
    assert again.check(preset, lambda _p: image(200)).status == "passed"


def test_a_golden_or_report_folder_that_cannot_be_written_is_one_line_not_a_traceback(tmp_path):
    blocker = tmp_path / "a-file"  # a file where a folder should be: no folder can go there
    blocker.write_text("")
    golden_dir = tmp_path / "golden"
    env = {"TOONLAB_GOLDEN_DIR": str(blocker / "golden")}
    done = _toonlab(env, "--update", "--preset", NAME, "--report", str(tmp_path / "report"))
    assert "Traceback" not in done.stderr and done.returncode == 1, done.stderr
    last = done.stderr.splitlines()[-1]
    assert last == f"toonlab: cannot write {blocker}/golden: Not a directory"
    env = {"TOONLAB_GOLDEN_DIR": str(golden_dir)}
    done = _toonlab(env, "--preset", NAME, "--report", str(blocker / "report"))
    assert "Traceback" not in done.stderr and done.returncode == 1, done.stderr
    last = done.stderr.splitlines()[-1]
    assert last == f"toonlab: cannot write {blocker}/report: Not a directory"
    assert not golden_dir.exists()


def test_a_report_that_cannot_be_written_whole_leaves_the_last_one(tmp_path, write_limit):
    from server.regress_report import write_html_report

    hostile = '<img src=x onerror="alert(1)">'  # a message or reason is text, never markup
    outcomes = [Outcome(NAME, "failed", f"{hostile} failed", 0.1, reasons=[hostile])]
    first = write_html_report(outcomes, f"GPU {hostile}", tmp_path).read_text()
    assert hostile not in first and "&lt;img src=x onerror=&quot;alert(1)&quot;&gt;" in first
    more = outcomes + [Outcome(f"preset-{i}", "passed", "matches", 0.1) for i in range(40)]
    write_limit(len(first.encode()) + 100)  # the longer page does not fit
    with pytest.raises(OSError):
        write_html_report(more, "GPU", tmp_path)
    write_limit(1 << 30)
    assert [p.name for p in tmp_path.iterdir()] == ["index.html"]
    assert (tmp_path / "index.html").read_text() == first


def test_add_baseline_without_a_family_refuses_the_goldens_own_renderer_and_writes_nothing(
    tmp_path,
):
    golden_dir = tmp_path / "golden"
    golden_dir.mkdir()
    # A golden llvmpipe made, the renderer this machine runs, that today's render does not match
    # (as after a change to the preset): --add-baseline would put NAME@llvmpipe.png beside it.
    (golden_dir / f"{NAME}.png").write_bytes(image(200))
    (golden_dir / "renderers.json").write_text(json.dumps({NAME: LLVMPIPE}))
    env = {"TOONLAB_GOLDEN_DIR": str(golden_dir)}
    report = ["--preset", NAME, "--report", str(tmp_path / "report")]
    before = files(golden_dir)
    done = _toonlab(env, "--update", "--add-baseline", *report)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stdout + done.stderr
    [line] = done.stderr.splitlines()
    assert line == (
        f"toonlab: the golden of {NAME} is already llvmpipe's (renderers.json): --add-baseline "
        "adds another renderer family's; to rebaseline the golden, run `toonlab regress "
        "--update` without it"
    )
    assert files(golden_dir) == before and not (tmp_path / "report").exists()
    # Where another family made the golden, the renderer's own family is added beside it.
    (golden_dir / "renderers.json").write_text(json.dumps({NAME: GPU}))
    done = _toonlab(env, "--update", "--add-baseline", *report)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "1 baselines added for llvmpipe" in done.stdout
    made = json.loads((golden_dir / "renderers.json").read_text())
    assert set(made) == {NAME, f"{NAME}@llvmpipe"} and made[NAME] == GPU
