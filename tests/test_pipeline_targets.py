"""Every edge and post technique builds exactly the targets it says it adds for its params,
over every combination of its enum and boolean parameters: the API validates ?target= and the
page's inspector lists targets from those declarations alone, without building anything."""

from __future__ import annotations

import pytest

from server import techniques
from server.preset import Preset
from server.render.plan import SceneInfo

from .helpers import switch_combinations

PASS_TECHNIQUES = sorted(n for n, t in techniques.REGISTRY.items() if t.kind != "material")


@pytest.mark.parametrize("name", PASS_TECHNIQUES)
def test_built_targets_are_the_declared_ones(name: str) -> None:
    tech = techniques.get(name)
    combos = switch_combinations(tech)
    assert combos
    for params in combos:
        for hdr in (False, True):
            built = {p.name for p in tech.build(params, SceneInfo(1, 64, 64, hdr=hdr))}
            assert built == set(tech.target_names(params)), (name, params)
            if tech.target_list is None:  # else its targets follow its params (the stencil)
                assert built <= set(tech.targets)


def test_the_api_lists_the_targets_the_worker_renders(client, renderer) -> None:
    """POST /api/targets is the page's inspector list: server/targets.py's names, titles that
    say where each comes from, a repeated technique suffixed, a stencil area's effect's earlier
    passes under stencil.vVALUE.; every name listed renders, any other is a 422."""
    body = {
        "size": [48, 40],
        "edges": [{"technique": "sobel"}, {"technique": "sobel"}],
        "post": [
            {
                "technique": "stencil",
                "params": {
                    "areas": [
                        {"effect": "blur", "params": {"form": "separable"}},
                        {"shape": "circle", "value": 2, "effect": "bloom"},
                    ]
                },
            }
        ],
    }
    r = client.post("/api/targets", json=body)
    assert r.status_code == 200
    targets = r.json()["targets"]
    sobel = ["sobel.horizontal", "sobel.edges", "sobel"]
    bloom = ["bright", "horizontal", "blur"]
    assert [t["name"] for t in targets] == [
        "final", "color", "normal", "depth",
        *sobel, *(n + "-2" for n in sobel),
        "stencil.mask", "stencil.v1.blur.horizontal", *(f"stencil.v2.bloom.{n}" for n in bloom),
        "stencil",
    ]  # fmt: skip
    titles = {t["name"]: t["title"] for t in targets}
    assert titles["sobel.edges-2"].startswith("from edge pass 2 (")
    assert titles["stencil.v2.bloom.blur"].startswith("from post pass 1 (Stencil")
    assert "finished image" in titles["final"]
    preset = Preset.model_validate(body)
    for t in targets:  # each renders (in process: the worker runs the same render core)
        assert renderer.render(preset, target=t["name"]).pixels.shape == (40, 48, 3), t
    assert client.post("/api/render?target=stencil.v2.bloom.blur", json=body).status_code == 200
    bad = client.post("/api/render?target=stencil.v3.blur.horizontal", json=body)
    assert bad.status_code == 422 and "stencil.v1.blur.horizontal" in bad.text
    refused = client.post("/api/targets", json={"post": [{"technique": "nope"}]})
    assert refused.status_code == 422
