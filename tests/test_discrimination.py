"""The discrimination suite (OpenUSD#1866's lesson): small but visible changes to
presets of every technique kind, each of which the regression must fail against its original's
golden. The mutants are tests/mutants.json; their figures under every candidate comparison are
bench/regress_compare.py's (bench/README.md)."""

from __future__ import annotations

import json

import pytest

from server.batch.sweep import resolve, set_path
from server.preset import Preset
from server.preset_store import PresetStore
from server.regress import Regression, compare
from server.render.png import decode_png

from .conftest import GOLDEN, PRESETS, REPO_ROOT

MUTANTS = json.loads((REPO_ROOT / "tests" / "mutants.json").read_text())["mutants"]
KINDS = {"material", "edge", "post", "stencil", "hdr"}


def mutant(m: dict) -> Preset:
    doc = PresetStore(PRESETS).load(m["preset"]).model_dump(mode="json")
    assert resolve(doc, m["path"], []) != m["value"], f"{m['name']} changes nothing"
    set_path(doc, m["path"], m["value"])
    return Preset.model_validate(doc)


def render_with(pool):
    def render(preset: Preset) -> bytes:
        return pool.call({"op": "render", "preset": preset.model_dump(mode="json")})["png"]

    return render


def test_the_mutants_cover_every_technique_kind_and_each_edge_method():
    assert {m["kind"] for m in MUTANTS} == KINDS
    assert len({m["name"] for m in MUTANTS}) == len(MUTANTS)
    store = PresetStore(PRESETS)
    edge_methods = {
        store.load(m["preset"]).edges[0].technique for m in MUTANTS if m["kind"] == "edge"
    }
    assert edge_methods == {
        "surface_angle", "backface", "edge_expansion", "shell", "sobel", "explicit_edges"
    }  # fmt: skip


@pytest.mark.parametrize("m", MUTANTS, ids=[m["name"] for m in MUTANTS])
def test_each_mutant_fails_against_its_originals_golden(m, worker_pool, tmp_path):
    regression = Regression(GOLDEN, tmp_path / "report", renderer="test")
    changed = mutant(m).model_copy(update={"name": m["preset"]})  # compared as the original
    outcome = regression.check(changed, render_with(worker_pool))
    assert outcome.status == "failed", f"{m['name']} ({m['change']}) passed: {outcome.figures}"
    assert outcome.reasons and outcome.baseline == m["preset"]


def test_creases_off_fails_though_under_half_a_percent_of_pixels_differ(worker_pool, tmp_path):
    """gooch-illustration-part without its white creases differs on 0.469 % of its pixels,
    under a plain 0.5 % pixel-count limit, and still fails."""
    [m] = [m for m in MUTANTS if m["name"] == "gooch-creases-off"]
    png = render_with(worker_pool)(mutant(m))
    golden = decode_png((GOLDEN / "gooch-illustration-part.png").read_bytes())
    assert compare(decode_png(png), golden).passed()  # the old rule: passed
    regression = Regression(GOLDEN, tmp_path / "report", renderer="test")
    outcome = regression.check(PresetStore(PRESETS).load(m["preset"]), lambda _p: png)
    assert outcome.status == "failed" and "connected run" in outcome.message
