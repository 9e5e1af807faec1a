"""The command line is not a web server: rendering a preset, and refusing one the server's limits
or its targets rule out, loads no FastAPI or Starlette (the rules it checks live in the domain,
server/render_limits.py, not in a router)."""

from __future__ import annotations

import json
import subprocess
import sys

from server.config import REPO_ROOT

from .conftest import PRESETS

SCRIPT = """
import contextlib, io, json, sys
from server.cli import main
codes = []
for argv in {runs!r}:
    with contextlib.redirect_stderr(io.StringIO()) as err:
        codes.append([main(argv), err.getvalue()])
web = sorted(m for m in sys.modules if m.split(".")[0] in ("fastapi", "starlette"))
print(json.dumps({{"codes": codes, "web": web}}))
"""


def test_the_cli_checks_and_renders_without_fastapi(tmp_path):
    preset = str(PRESETS / "cel-two-tone-teapot.json")
    out = str(tmp_path / "a.png")
    runs = [
        ["render", preset, "--size", "32x32", "--target", "nope", "-o", out],
        ["render", preset, "--size", "4000x32", "-o", out],
        ["render", preset, "--size", "32x32", "-o", out],
    ]
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT.format(runs=runs)],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout.strip().splitlines()[-1])
    (target, target_err), (size, size_err), (render, _) = report["codes"]
    assert target == 2 and "unknown target 'nope'" in target_err
    assert size == 2 and "TOONLAB_MAX_SIZE" in size_err
    assert render == 0 and (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert report["web"] == []
