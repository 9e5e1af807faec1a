"""The toonlab command line: render, and the serve command's refusal to expose by accident."""

from __future__ import annotations

import json
import subprocess
import sys

from server.config import REPO_ROOT
from server.render.png import decode_png

from .conftest import PRESETS


def toonlab(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "server.cli", *args],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_render_command(tmp_path):
    out = tmp_path / "out.png"
    src = PRESETS / "cel-two-tone-teapot.json"
    done = subprocess.run(
        [sys.executable, "-m", "server.cli", "render", str(src), "-o", str(out), "--size", "80x60"],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert decode_png(out.read_bytes()).shape == (60, 80, 3)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"material": {"technique": "cel", "params": {"threshold": 3}}}))
    failed = subprocess.run(
        [sys.executable, "-m", "server.cli", "render", str(bad), "-o", str(out)],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert failed.returncode == 2 and "threshold" in failed.stderr


def test_render_command_target_and_bad_size(tmp_path):
    out = tmp_path / "n.png"
    src = PRESETS / "cel-two-tone-teapot.json"
    assert (
        toonlab(
            "render", str(src), "-o", str(out), "--size", "64x64", "--target", "normal"
        ).returncode
        == 0
    )
    assert decode_png(out.read_bytes())[0, 0].tolist() == [128, 128, 255]  # background normal
    bad = toonlab("render", str(src), "-o", str(out), "--size", "big")
    assert bad.returncode == 2 and "WIDTHxHEIGHT" in bad.stderr


def test_serve_refuses_other_addresses_without_expose():
    done = toonlab("serve", "--host", "0.0.0.0", "--port", "8999", timeout=30)
    assert done.returncode == 2
    assert "--expose" in done.stderr and "0.0.0.0" in done.stderr


def test_gl_lists_the_devices_and_regress_writes_a_record_per_preset(tmp_path):
    gl = toonlab("gl", "--json", str(tmp_path / "gl.json"))
    assert gl.returncode == 0, gl.stderr
    devices = json.loads((tmp_path / "gl.json").read_text())
    first = devices[0]
    assert first["device"] == 0 and gl.stdout.startswith(f"device 0: {first['renderer']} |")
    assert first["limits"]["max_texture_size"] >= 2048

    record_file = tmp_path / "record.json"
    done = toonlab(
        "regress",
        "--preset",
        "cel-two-tone-teapot",
        "--json",
        str(record_file),
        "--report",
        str(tmp_path / "report"),
    )
    assert done.returncode == 0, done.stdout + done.stderr
    record = json.loads(record_file.read_text())
    assert record["renderer"].startswith(first["renderer"])
    assert record["tolerance"]["channel"] == 8 and record["tolerance"]["max_fraction"] == 0.005
    [entry] = record["presets"]
    assert (entry["name"], entry["status"]) == ("cel-two-tone-teapot", "passed")
    assert entry["fraction_differing"] <= 0.005
    assert isinstance(entry["max_channel_diff"], int) and 0 <= entry["max_channel_diff"] <= 255
    assert entry["golden_renderer"]
