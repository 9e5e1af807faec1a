"""Every edge and post technique builds exactly the targets it says it adds for its params,
over every combination of its enum and boolean parameters: the API validates ?target= and the
page's inspector lists targets from those declarations alone, without building anything."""

from __future__ import annotations

import pytest

from server import techniques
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
