"""Depth of field against numpy: the circle of confusion by the thin-lens formula from the
G-buffer's depth read back, and the gather (|o| <= min of both radii) over the `color` target
read back, within 1/255; in focus is sharp, out of focus is not."""

from __future__ import annotations

import numpy as np
import pytest

from tests.helpers import preset

SIZE = 64


def scene(**dof) -> object:
    # The teapot seen close and from the side: its depths span about 2 units.
    return preset(
        size=[SIZE, SIZE],
        material={"technique": "gooch"},
        scene={
            "camera": {
                "type": "perspective",
                "eye": [2.2, 0.6, 1.2],
                "target": [0, 0, 0],
                "near": 0.5,
                "far": 8.0,
            }
        },
        post=[{"technique": "dof", "params": dof}],
    )


def gather(image: np.ndarray, radius: np.ndarray, reach: int) -> np.ndarray:
    h, w = radius.shape
    img = np.pad(image, ((reach, reach), (reach, reach), (0, 0)), mode="edge")
    rad = np.pad(radius, reach, mode="edge")
    total = np.zeros_like(image)
    count = np.zeros((h, w))
    for dy in range(-reach, reach + 1):  # rows top-down: the sign of dy does not matter here
        for dx in range(-reach, reach + 1):
            r_s = rad[reach + dy : reach + dy + h, reach + dx : reach + dx + w]
            m = np.minimum(radius, r_s)
            take = np.float32(dx * dx + dy * dy) <= m * m
            total += take[..., None] * img[reach + dy : reach + dy + h, reach + dx : reach + dx + w]
            count += take
    return total / count[..., None]


@pytest.mark.parametrize("addressing", ["texel_fetch", "rectangle"])
def test_dof_matches_the_thin_lens_formula_and_the_gather(renderer, addressing):
    p = scene(focus_distance=2.0, aperture=12.0, max_radius=4, addressing=addressing)
    color = renderer.render(p, target="color").pixels.astype(np.float64) / 255.0
    final = renderer.render(p, keep=("normal", "dof.coc")).pixels.astype(np.int32)
    targets = renderer.last_targets
    depth = renderer.read_float(targets["gbuffer"])[..., 3]
    coc = renderer.read_float(targets["dof.coc"])
    near, far = 0.5, 8.0
    s = near + depth * (far - near)
    want = np.minimum(0.5 * 12.0 * np.abs(s - 2.0) / s, 4.0)
    assert np.allclose(coc[..., 3], want, atol=1e-4)
    assert np.allclose(coc[..., 0], want / 4.0, atol=1e-4)
    assert want.min() < 0.5 and want.max() == 4.0  # sharp and fully blurred parts both present
    expected = np.round(gather(color, coc[..., 3].astype(np.float32), 4) * 255.0)
    assert np.abs(expected - final).max() <= 1


def test_zero_aperture_is_the_image(renderer):
    p = scene(aperture=0.0)
    assert np.array_equal(renderer.render(p).pixels, renderer.render(p, target="color").pixels)


def test_what_is_in_focus_stays_sharp(renderer):
    p = scene(focus_distance=2.0, aperture=10.0, max_radius=4)
    color = renderer.render(p, target="color").pixels.astype(int)
    final = renderer.render(p, keep=("dof.coc",)).pixels.astype(int)
    radius = renderer.read_float(renderer.last_targets["dof.coc"])[..., 3]
    sharp = radius < 1.0
    assert sharp.sum() > 20
    assert np.array_equal(final[sharp], color[sharp])
    assert np.abs(final - color)[radius >= 2.0].max() > 10
