"""A golden folder a person edited by hand: renderers.json broken, a golden truncated, a folder
where a golden should be. `toonlab regress` and the golden route name the file and what is
wrong; nothing is written over what cannot be read, and nothing answers with a traceback."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.preset_store import PresetStore
from server.regress import GoldenFolderError, Regression, read_renderers

from .conftest import PRESETS, make_settings
from .test_regress_baselines import LLVMPIPE, NAME, _toonlab, files, image

BROKEN_RENDERERS = [
    ('{"cel-two-tone-teapot": "llvmpipe"', "not JSON"),
    (json.dumps([NAME]), "an object of baseline name: renderer, not a list"),
    (json.dumps({NAME: 3}), f"{NAME!r}: the renderer that made it must be a string, not 3"),
    (json.dumps({"no such/name": LLVMPIPE}), "'no such/name': not a baseline name"),
    (json.dumps({f"{NAME}@NVidia": LLVMPIPE}), f"'{NAME}@NVidia': not a baseline name"),
]


@pytest.fixture
def preset():
    return PresetStore(PRESETS).load(NAME)


@pytest.mark.parametrize(("text", "words"), BROKEN_RENDERERS)
def test_a_broken_renderers_json_is_refused_naming_the_file_and_what_is_wrong(
    tmp_path, text, words
):
    golden_dir = tmp_path / "golden"
    golden_dir.mkdir()
    (golden_dir / "renderers.json").write_text(text)
    with pytest.raises(GoldenFolderError) as caught:
        Regression(golden_dir, tmp_path / "report", LLVMPIPE)
    message = str(caught.value)
    assert message.startswith(f"{golden_dir / 'renderers.json'}: ") and words in message
    assert "\n" not in message


def test_renderers_json_reads_as_it_is_written(tmp_path):
    assert read_renderers(tmp_path / "renderers.json") == {}  # none yet: no baselines
    made = {NAME: LLVMPIPE, f"{NAME}@nvidia": "NVIDIA | 4.6"}
    (tmp_path / "renderers.json").write_text(json.dumps(made))
    assert read_renderers(tmp_path / "renderers.json") == made
    (tmp_path / "renderers.json").unlink()
    (tmp_path / "renderers.json").mkdir()
    with pytest.raises(GoldenFolderError, match="renderers.json: cannot read it: Is a directory"):
        read_renderers(tmp_path / "renderers.json")


def test_regress_refuses_a_broken_renderers_json_before_it_renders_and_writes_nothing(tmp_path):
    golden_dir = tmp_path / "golden"
    golden_dir.mkdir()
    report = tmp_path / "report"
    env = {"TOONLAB_GOLDEN_DIR": str(golden_dir)}
    for text, words in BROKEN_RENDERERS[:2]:
        (golden_dir / "renderers.json").write_text(text)
        before = files(golden_dir)
        for args in ((), ("--update",), ("--update", "--add-baseline")):
            done = _toonlab(env, *args, "--preset", NAME, "--report", str(report))
            assert done.returncode == 2, (args, done.stdout, done.stderr)
            assert "Traceback" not in done.stderr
            [line] = done.stderr.splitlines()
            assert line.startswith(f"toonlab: {golden_dir / 'renderers.json'}: ") and words in line
            assert files(golden_dir) == before and not report.exists()


def test_a_golden_that_cannot_be_read_is_an_error_naming_it(preset, tmp_path):
    golden_dir = tmp_path / "golden"
    regression = Regression(golden_dir, tmp_path / "report", LLVMPIPE)
    assert regression.check(preset, lambda _p: image(200), update=True).status == "updated"
    golden = golden_dir / f"{NAME}.png"
    whole = golden.read_bytes()
    cut = whole[: len(whole) // 2]
    for broken, words in ((cut, "a truncated or corrupt PNG"), (b"GIF89a", "not a PNG")):
        golden.write_bytes(broken)
        before = files(golden_dir)
        outcome = regression.check(preset, lambda _p: image(200))
        assert outcome.status == "error" and outcome.message.startswith(f"cannot read {NAME}.png")
        assert words in outcome.message, outcome.message
        added = regression.check(preset, lambda _p: image(200), update=True, add_baseline="x")
        assert added.status == "error" and files(golden_dir) == before  # nothing approved
    golden.write_bytes(whole)
    (golden_dir / f"{NAME}@gpu.png").mkdir()  # a folder where a baseline should be
    outcome = regression.check(preset, lambda _p: image(200))
    assert outcome.status == "error", outcome
    assert outcome.message == f"cannot read {NAME}@gpu.png: a folder, not a PNG"
    (golden_dir / f"{NAME}@gpu.png").rmdir()
    golden.unlink()
    golden.mkdir()
    outcome = regression.check(preset, lambda _p: image(200))
    assert outcome.status == "error"
    assert outcome.message == f"cannot read {NAME}.png: a folder, not a PNG"


def test_the_command_names_a_broken_golden_and_a_broken_tolerance(tmp_path):
    presets = tmp_path / "presets"
    presets.mkdir()
    small = PresetStore(PRESETS).load(NAME).model_copy(update={"size": (96, 96)})
    PresetStore(presets).save(small)
    golden_dir = tmp_path / "golden"
    env = {"TOONLAB_PRESETS_DIR": str(presets), "TOONLAB_GOLDEN_DIR": str(golden_dir)}
    report = ["--report", str(tmp_path / "report")]
    assert _toonlab(env, "--update", *report).returncode == 0
    golden = golden_dir / f"{NAME}.png"
    whole = golden.read_bytes()
    golden.write_bytes(whole[:100])
    done = _toonlab(env, *report)
    assert done.returncode == 1 and "Traceback" not in done.stderr, done.stderr
    assert f"cannot read {NAME}.png: a truncated or corrupt PNG" in done.stdout, done.stdout
    golden.write_bytes(whole)
    doc = {"reason": "why", "tolerance": {"channel": 8.7}}
    (golden_dir / f"{NAME}.tolerance.json").write_text(json.dumps(doc))
    done = _toonlab(env, *report)
    assert done.returncode == 1 and "Traceback" not in done.stderr, done.stderr
    words = f"{NAME}.tolerance.json: tolerance channel must be a whole number, not 8.7"
    assert words in done.stdout, done.stdout


def test_the_golden_route_answers_in_the_error_shape_for_what_it_cannot_serve(tmp_path: Path):
    from server.api.app import create_app

    golden_dir = tmp_path / "golden"
    golden_dir.mkdir()
    (golden_dir / "renderers.json").write_text("[not json")  # the route does not read it
    (golden_dir / f"{NAME}.png").write_bytes(image(200))
    (golden_dir / "cel-three-tone-torus.png").mkdir()
    # Not entered: nothing here reaches the worker, so none is started.
    settings = make_settings(tmp_path, golden_dir=golden_dir)
    client = TestClient(create_app(settings), base_url="http://127.0.0.1:8000")
    served = client.get(f"/api/presets/{NAME}/golden.png")
    assert served.status_code == 200 and served.content == image(200)
    folder = client.get("/api/presets/cel-three-tone-torus/golden.png")
    assert folder.status_code == 404, folder.text
    assert folder.json()["detail"] == {
        "error": "not_found",
        "message": "no golden image for preset 'cel-three-tone-torus'",
    }


def test_json_nested_past_what_python_parses_is_named_not_a_traceback(preset, tmp_path):
    golden_dir = tmp_path / "golden"
    golden_dir.mkdir()
    deep = "[" * 100_000 + "]" * 100_000
    (golden_dir / "renderers.json").write_text(deep)
    with pytest.raises(GoldenFolderError, match="renderers.json: not JSON"):
        Regression(golden_dir, tmp_path / "report", LLVMPIPE)
    (golden_dir / "renderers.json").unlink()
    regression = Regression(golden_dir, tmp_path / "report", LLVMPIPE)
    regression.check(preset, lambda _p: image(200), update=True)
    tolerance = golden_dir / f"{NAME}.tolerance.json"
    tolerance.write_text(deep)
    outcome = regression.check(preset, lambda _p: image(200))
    assert outcome.status == "error" and f"{NAME}.tolerance.json: " in outcome.message
    tolerance.unlink()
    tolerance.mkdir()  # a folder where the file should be: not taken for no tolerance
    outcome = regression.check(preset, lambda _p: image(200))
    assert outcome.status == "error", outcome
    assert outcome.message == f"tolerance: {NAME}.tolerance.json: cannot read it: Is a directory"
