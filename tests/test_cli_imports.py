"""The command line is not a web server: rendering a preset, and refusing one the server's limits
or its targets rule out, loads no FastAPI or Starlette (the rules it checks live in the domain,
server/render_limits.py, not in a router)."""

from __future__ import annotations

from .conftest import PRESETS
from .helpers import run_script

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
    report = run_script(SCRIPT.format(runs=runs))
    (target, target_err), (size, size_err), (render, _) = report["codes"]
    assert target == 2 and "unknown target 'nope'" in target_err
    assert size == 2 and "TOONLAB_MAX_SIZE" in size_err
    assert render == 0 and (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert report["web"] == []
