"""Golden-image regression through the real worker, and proof that the comparison bites."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from server.config import REPO_ROOT
from server.preset import Preset
from server.preset_store import PresetStore
from server.regress import Regression, compare, write_junit
from server.render.png import decode_png

from .conftest import GOLDEN, PRESETS

REPORT = REPO_ROOT / "regress-report"
PRESET_NAMES = PresetStore(PRESETS).names()


def render_with(pool):
    def render(preset: Preset) -> bytes:
        return pool.call({"op": "render", "preset": preset.model_dump(mode="json")})["png"]

    return render


def test_there_are_presets_and_each_has_a_golden():
    assert len([n for n in PRESET_NAMES if n.startswith("cel-")]) >= 5
    missing = [n for n in PRESET_NAMES if not (GOLDEN / f"{n}.png").is_file()]
    assert not missing, f"presets without a golden: {missing} (toonlab regress --update)"
    renderers = json.loads((GOLDEN / "renderers.json").read_text())
    assert set(PRESET_NAMES) <= set(renderers)


@pytest.fixture(scope="module")
def golden_pool(tmp_path_factory):
    """A worker of its own, fresh: a golden must hold whatever ran before it (and the presets
    run here in reverse order, so none follows the presets it used to lean on; the shuffled and
    fresh-worker orders are tests/test_order_independence.py's)."""
    from server.worker.pool import WorkerPool
    from server.worker.protocol import WorkerConfig

    from .conftest import make_settings

    settings = make_settings(tmp_path_factory.mktemp("golden"))
    pool = WorkerPool(WorkerConfig.from_settings(settings), deadline=30.0)
    pool.start()
    yield pool
    pool.close()


@pytest.mark.parametrize("name", PRESET_NAMES[::-1])
def test_preset_matches_its_golden(name, golden_pool):
    regression = Regression(GOLDEN, REPORT, renderer="test")
    outcome = regression.check(PresetStore(PRESETS).load(name), render_with(golden_pool))
    assert outcome.status == "passed", outcome.message


def test_comparison_catches_a_one_parameter_change(worker_pool, tmp_path):
    golden_dir = tmp_path / "golden"
    regression = Regression(golden_dir, tmp_path / "report", renderer="test")
    base = PresetStore(PRESETS).load("cel-two-tone-teapot")
    assert base.material.params.threshold == 0.5
    render = render_with(worker_pool)
    assert regression.check(base, render, update=True).status == "updated"
    moved = base.model_copy(deep=True)
    moved.material.params.threshold = 0.55
    outcome = regression.check(moved, render)
    assert outcome.status == "failed", outcome.message
    assert (tmp_path / "report" / "cel-two-tone-teapot.actual.png").is_file()
    diff = decode_png((tmp_path / "report" / "cel-two-tone-teapot.diff.png").read_bytes())
    assert ((diff == [255, 0, 0]).all(axis=2)).sum() > 0.005 * diff.shape[0] * diff.shape[1]
    # The unchanged preset, rendered again, passes.
    assert regression.check(base, render).status == "passed"


def test_missing_golden_fails_and_is_not_created(worker_pool, tmp_path):
    regression = Regression(tmp_path / "golden", tmp_path / "report", renderer="test")
    outcome = regression.check(
        PresetStore(PRESETS).load("cel-two-tone-teapot"), render_with(worker_pool)
    )
    assert outcome.status == "missing" and "--update" in outcome.message
    assert not (tmp_path / "golden").exists()


def test_compare_tolerance_edges():
    import numpy as np

    a = np.zeros((10, 10, 3), np.uint8)
    b = a.copy()
    b[0, 0] = 8  # within the per-channel threshold
    assert compare(b, a).differing == 0
    b[0, 0] = 9
    result = compare(b, a)
    assert result.differing == 1 and result.max_channel_diff == 9
    assert not result.passed(max_fraction=0.005)  # 1 % of 100 pixels
    assert compare(np.zeros((4, 4, 3), np.uint8), a).fraction == 1.0  # size mismatch


def test_junit_report(tmp_path):
    from server.regress import Outcome

    path = tmp_path / "junit.xml"
    write_junit(
        [
            Outcome("a", "passed", "ok", 0.1),
            Outcome("b", "failed", "3% differ", 0.2),
            Outcome("c", "error", "boom", 0.0),
        ],
        path,
    )
    suite = ET.parse(path).getroot()
    assert suite.get("tests") == "3" and suite.get("failures") == "1" and suite.get("errors") == "1"
    cases = {c.get("name"): c for c in suite}
    assert cases["b"].find("failure").get("message") == "3% differ"


def test_regress_command_end_to_end(tmp_path):
    """`toonlab regress` as a team would run it in CI: exit codes, table, JUnit, rebaseline."""
    presets = tmp_path / "presets"
    presets.mkdir()
    store = PresetStore(presets)
    small = PresetStore(PRESETS).load("cel-two-tone-teapot").model_copy(update={"size": (96, 96)})
    store.save(small)
    env = {
        **os.environ,
        "TOONLAB_PRESETS_DIR": str(presets),
        "TOONLAB_GOLDEN_DIR": str(tmp_path / "golden"),
    }
    cmd = [
        sys.executable,
        "-m",
        "server.cli",
        "regress",
        "--report",
        str(tmp_path / "report"),
        "--junit",
        str(tmp_path / "junit.xml"),
    ]

    def run(*extra: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [*cmd, *extra], env=env, cwd=REPO_ROOT, capture_output=True, text=True, timeout=120
        )

    first = run()
    assert first.returncode == 1 and "missing" in first.stdout
    assert ET.parse(tmp_path / "junit.xml").getroot().get("failures") == "1"
    updated = run("--update")
    assert updated.returncode == 0 and (tmp_path / "golden" / f"{small.name}.png").is_file()
    made_by = json.loads((tmp_path / "golden" / "renderers.json").read_text())[small.name]
    assert made_by in updated.stdout  # "N of M goldens written by <renderer>"
    again = run()
    assert again.returncode == 0, again.stdout + again.stderr
    assert "1 passed, 0 failed" in again.stdout
    assert "] 1/1 done, 0 failed" in again.stderr  # the progress bar: done, failed, rate
    moved = small.model_copy(deep=True)
    moved.material.params.threshold = 0.55
    store.save(moved)
    failed = run()
    assert failed.returncode == 1 and "failed" in failed.stdout
    assert (tmp_path / "report" / f"{small.name}.diff.png").is_file()
