"""Goldens made on llvmpipe pass on Mesa's softpipe: another, independent GL on the
same machine (its own rasterisation, rounding and sampling), through `toonlab regress` as a
user runs it. One preset of each technique kind, rendered as it is; the whole set passes too
(bench/README.md), but softpipe takes minutes for it."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from server.config import REPO_ROOT

# One of each kind: material, edges (the worst of the per-pixel count's failures on softpipe:
# 1.14 % of pixels), post (the emboss's rounding), stencil, HDR, and the thresholded hatching
# (its mip level at grazing angles, which renderers may approximate differently).
SUBSET = [
    "tf2-teapot",
    "hatching-cross-torus",
    "gooch-illustration-teapot",
    "post-convolution-emboss-teapot",
    "post-stencil-effects-teapot",
    "post-hdr-reinhard-teapot",
]


def test_llvmpipe_goldens_pass_on_softpipe(tmp_path):
    record_file = tmp_path / "record.json"
    cmd = [sys.executable, "-m", "server.cli", "regress", "--json", str(record_file)]
    cmd += ["--report", str(tmp_path / "report")]
    for name in SUBSET:
        cmd += ["--preset", name]
    env = {**os.environ, "GALLIUM_DRIVER": "softpipe", "TOONLAB_WARM_PRESET": ""}
    done = subprocess.run(cmd, env=env, cwd=REPO_ROOT, capture_output=True, text=True, timeout=600)
    record = json.loads(record_file.read_text())
    assert record["renderer"].startswith("softpipe"), record["renderer"]
    statuses = {p["name"]: p["status"] for p in record["presets"]}
    assert statuses == dict.fromkeys(SUBSET, "passed"), done.stdout
    assert done.returncode == 0, done.stdout + done.stderr
    for entry in record["presets"]:
        assert entry["baseline"] == entry["name"]  # the llvmpipe golden, no softpipe baseline
        assert entry["golden_renderer"].startswith("llvmpipe")
    # A plain per-pixel count (0.5 % of pixels) would fail some of these.
    assert max(p["figures"]["pixel_fraction"] for p in record["presets"]) > 0.005


def test_a_mutant_rendered_on_softpipe_still_fails(tmp_path):
    """Across renderers too: the creases switched off, rendered on softpipe, against the
    llvmpipe golden (all 27 mutants do, bench/README.md; one here)."""
    doc = json.loads((REPO_ROOT / "presets" / "gooch-illustration-part.json").read_text())
    doc["edges"][0]["params"]["creases"] = False
    presets = tmp_path / "presets"
    presets.mkdir()
    (presets / "gooch-illustration-part.json").write_text(json.dumps(doc))
    record_file = tmp_path / "record.json"
    cmd = [sys.executable, "-m", "server.cli", "regress", "--json", str(record_file)]
    cmd += ["--report", str(tmp_path / "report")]
    env = {
        **os.environ,
        "GALLIUM_DRIVER": "softpipe",
        "TOONLAB_WARM_PRESET": "",
        "TOONLAB_PRESETS_DIR": str(presets),
    }
    done = subprocess.run(cmd, env=env, cwd=REPO_ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 1, done.stdout + done.stderr
    [entry] = json.loads(record_file.read_text())["presets"]
    assert entry["status"] == "failed" and entry["renderer"].startswith("softpipe")
    assert any("connected run" in r for r in entry["reasons"])
