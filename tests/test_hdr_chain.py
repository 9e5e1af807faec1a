"""An HDR frame keeps values over 1 through every pass before its tone mapper: ink layers'
composites, effects that clamp (contrast, sepia) and the passes of a chain all write float
targets when the scene is float. Identity passes placed before tone mapping change nothing."""

from __future__ import annotations

import json

import numpy as np
import pytest

from server.config import REPO_ROOT
from server.preset import Preset

BASE = json.loads((REPO_ROOT / "presets" / "post-hdr-reinhard-teapot.json").read_text())
IDENTITIES = {
    "edge that inks nothing": ([{"technique": "surface_angle", "params": {"threshold": 0.0}}], []),
    "contrast 1": ([], [{"technique": "contrast", "params": {"contrast": 1.0}}]),
    "sepia amount 0": ([], [{"technique": "sepia", "params": {"amount": 0.0}}]),
    "grayscale amount 0": ([], [{"technique": "grayscale", "params": {"amount": 0.0}}]),
}


def hdr(edges: list, before: list) -> Preset:
    data = {**BASE, "size": [96, 96], "samples": 1, "edges": edges}
    data["post"] = [*before, *BASE["post"]]
    return Preset.model_validate(data)


@pytest.mark.parametrize("name", sorted(IDENTITIES))
def test_identity_passes_before_tone_mapping_keep_hdr_values(renderer, name) -> None:
    reference = renderer.render(hdr([], []), keep=("color",)).pixels
    assert renderer.read_float(renderer.last_targets["color"])[..., :3].max() > 2.0
    edges, before = IDENTITIES[name]
    again = renderer.render(hdr(edges, before)).pixels
    assert np.array_equal(again, reference), name


@pytest.mark.parametrize(
    "entry",
    [
        {"technique": "sepia"},
        {"technique": "contrast", "params": {"contrast": 1.2}},
        {"technique": "grayscale"},
        {"technique": "blur"},
        {"technique": "shockwave"},
        {"technique": "stencil", "params": {"areas": [{"effect": "sepia"}]}},
    ],
    ids=lambda e: e["technique"],
)
@pytest.mark.parametrize("frame", ["off", "rgba16f", "rgba32f"])
def test_a_post_effect_writes_the_frames_format(renderer, entry, frame) -> None:
    """As shaders/README.md says: on an HDR frame a post effect writes the scene's float format
    and keeps values over 1; on an 8-bit frame it writes 8 bits, 0..1."""
    p = Preset.model_validate(
        {**BASE, "size": [64, 64], "samples": 1, "hdr": frame, "post": [entry]}
    )
    renderer.render(p)
    out = renderer.last_output
    values = renderer.read_float(out)[..., :3]
    scene_format = {"off": "f1", "rgba16f": "f2", "rgba32f": "f4"}[frame]
    assert out.textures[0].dtype == scene_format
    if frame == "off":
        assert values.max() <= 1.0
    else:
        assert values.max() > 1.5  # the lights' intensity 3 survives the effect
