"""HDR: the preset's float scene target keeps values above 1 (an 8-bit one clips them), the
tone-mapping operators against their formulas on the float `color` target read back (within
1/255), and bloom's bright pass, blur and add against numpy on float targets."""

from __future__ import annotations

import numpy as np
import pytest

from server.techniques.post.blur import weights
from server.techniques.post.tone_mapping import LUMINANCE
from tests.helpers import preset

from .test_post_effects import blur_numpy

SIZE = 64


def scene(post: list[dict], hdr: str = "rgba32f", **changes) -> object:
    """TF2 shading under a light of intensity 3: lit parts reach about 4."""
    return preset(
        size=[SIZE, SIZE],
        hdr=hdr,
        material={"technique": "tf2"},
        scene={"lights": [{"intensity": 3.0}]},
        post=post,
        **changes,
    )


def scene_values(renderer, p) -> np.ndarray:
    renderer.render(p, target="color")
    return renderer.read_float(renderer.last_targets["color"])[..., :3].astype(np.float64)


@pytest.mark.parametrize(("hdr", "samples"), [("rgba16f", 1), ("rgba32f", 4)])
def test_a_float_scene_keeps_values_above_one(renderer, hdr, samples):
    hdr_values = scene_values(renderer, scene([], hdr=hdr, samples=samples))
    ldr = scene_values(renderer, scene([], hdr="off", samples=samples))
    assert hdr_values.max() > 2.0 and ldr.max() <= 1.0
    assert renderer.last_targets["color"].textures[0].dtype == "f1"
    # Below 1 the two agree (within the 8-bit step), away from bright pixels: with MSAA an
    # edge pixel averages samples, which an 8-bit target clipped first.
    padded = np.pad(hdr_values.max(axis=2), 1, mode="edge")
    near = np.max([padded[dy : dy + SIZE, dx : dx + SIZE] for dy in range(3) for dx in range(3)], 0)
    low = near < 0.9
    assert low.sum() > 1000
    assert np.abs(hdr_values[low] - ldr[low]).max() <= 1 / 255 + 1e-3


def reinhard(x: np.ndarray, white: float) -> np.ndarray:
    lum = x @ np.array(LUMINANCE)
    ld = lum * (1 + lum / white**2) / (1 + lum)
    scale = np.divide(ld, lum, out=np.zeros_like(lum), where=lum > 0)
    return x * scale[..., None]


def aces(x: np.ndarray) -> np.ndarray:
    return x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)


OPERATORS = [
    ({"operator": "reinhard", "white": 3.0}, lambda x: reinhard(x, 3.0)),
    ({"operator": "reinhard", "white": 1000.0, "exposure": 1.0}, lambda x: reinhard(x, 1000.0)),
    ({"operator": "aces", "exposure": -0.5}, aces),
    ({"operator": "clamp"}, lambda x: x),
]


@pytest.mark.parametrize(("params", "formula"), OPERATORS)
def test_tone_mapping_matches_its_formula(renderer, params, formula):
    p = scene([{"technique": "tone_mapping", "params": params}])
    hdr = scene_values(renderer, p)
    final = renderer.render(p).pixels.astype(np.int32)
    x = hdr * 2.0 ** params.get("exposure", 0.0)
    want = np.round(np.clip(formula(x), 0.0, 1.0) * 255.0)
    assert np.abs(want - final).max() <= 1
    # The highlights keep their gradations under a tone map; clamping flattens them to white.
    bright = hdr.min(axis=2) > 1.2
    assert bright.sum() > 20
    levels = len(np.unique(final[bright], axis=0))
    assert levels == 1 if params["operator"] == "clamp" else levels > 10


def test_bloom_matches_numpy(renderer):
    params = {"threshold": 1.2, "radius": 4, "intensity": 0.7}
    p = scene([{"technique": "bloom", "params": params}])
    hdr = scene_values(renderer, p)
    renderer.render(p, keep=("bloom.bright", "bloom.blur", "bloom"))
    t = renderer.last_targets
    lum = hdr @ np.array(LUMINANCE)
    bright = np.where(
        lum[..., None] > 1.2, hdr * ((lum - 1.2) / np.maximum(lum, 1e-9))[..., None], 0
    )
    got = renderer.read_float(t["bloom.bright"])[..., :3]
    assert np.allclose(got, bright, atol=1e-5) and bright.max() > 0.5
    blurred = blur_numpy(bright, weights("gaussian", 4))
    assert np.allclose(renderer.read_float(t["bloom.blur"])[..., :3], blurred, atol=1e-4)
    out = renderer.read_float(t["bloom"])[..., :3]
    assert t["bloom"].textures[0].dtype == "f4"  # HDR kept for a tone mapping after it
    assert np.allclose(out, hdr + 0.7 * blurred, atol=1e-4)
    # The light spreads: pixels under the threshold gain light near the highlights.
    assert ((lum < 1.0) & (out.sum(axis=2) > hdr.sum(axis=2) + 0.05)).sum() > 20


def test_bloom_then_aces_renders_in_8_bits(renderer):
    p = scene([{"technique": "bloom"}, {"technique": "tone_mapping"}], hdr="rgba16f")
    pixels = renderer.render(p).pixels
    assert pixels.shape == (SIZE, SIZE, 3) and 0 < pixels.max() < 255
