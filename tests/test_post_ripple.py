"""Heat ripple: the four passes as targets, zero amplitude is the identity, the lecture's
artefact (an object out of the water bleeding into the ripples) and its depth-aware fix on a
scene built for it, and the animation by time and speed."""

from __future__ import annotations

import numpy as np
import pytest

from tests.helpers import preset

RED = "#ff0000"
BOTTOM = "#000080"  # the background: the lake bottom seen through the water


def floating_sphere(size: int = 96, time_scene: dict | None = None, **ripple) -> object:
    """A red sphere just above the water plane, seen from above: every water pixel beside it
    is within a few pixels of red in the image, so an unfixed ripple samples red into it."""
    params = {"level": -1.05, "amplitude": 6.0, "opacity": 0.0, **ripple}
    return preset(
        size=[size, size],
        scene={
            "mesh": {"source": "builtin:sphere", "detail": 32},
            "camera": {"type": "perspective", "eye": [0, 1.6, 4.0], "target": [0, -0.6, 0]},
            "background": BOTTOM,
        },
        material={"technique": "cel", "params": {"mode": "single", "lit_color": RED}},
        post=[{"technique": "ripple", "params": params}],
    )


def red_in_water(renderer, p) -> tuple[int, int]:
    """(red pixels inside the water's mask in the refracted image, mask pixels)."""
    mask = renderer.render(p, target="ripple.water").pixels[..., 2] > 127
    out = renderer.render(p, target="ripple.refract").pixels.astype(int)
    red = (out[..., 0] > 128) & (out[..., 2] < 100)
    return int((red & mask).sum()), int(mask.sum())


def test_the_four_passes_are_targets(renderer):
    p = floating_sphere(size=48)
    color = renderer.render(p, target="color").pixels
    assert np.array_equal(renderer.render(p, target="ripple.scene").pixels, color)
    water = renderer.render(p, target="ripple.water").pixels
    assert (water[..., 2] > 127).any() and (water[..., 2] == 0).any()  # water and not-water
    assert (water[..., :2][water[..., 2] == 0] == 0).all()  # cleared to (0, 0) off the water
    for name in ("ripple.refract", "ripple"):
        assert renderer.render(p, target=name).pixels.shape == (48, 48, 3)


@pytest.mark.parametrize("depth_aware", [False, True])
def test_zero_amplitude_is_the_identity(renderer, depth_aware):
    p = floating_sphere(amplitude=0.0, depth_aware=depth_aware)
    color = renderer.render(p, target="color").pixels
    assert np.array_equal(renderer.render(p).pixels, color)
    p = floating_sphere(amplitude=0.0, depth_aware=depth_aware, opacity=0.5)
    assert np.array_equal(renderer.render(p, target="ripple.refract").pixels, color)


def test_the_artefact_and_the_depth_aware_fix(renderer):
    bled, mask = red_in_water(renderer, floating_sphere(depth_aware=False))
    assert mask > 1000 and bled > 20  # the lecture's artefact: red inside the water
    fixed, mask_fixed = red_in_water(renderer, floating_sphere(depth_aware=True))
    assert mask_fixed == mask and fixed == 0


def test_the_fix_still_ripples_what_is_under_water(renderer):
    """The sphere half under water: its submerged part is still perturbed with the fix on."""
    p = floating_sphere(level=0.0, depth_aware=True)
    mask = renderer.render(p, target="ripple.water").pixels[..., 2] > 127
    color = renderer.render(p, target="color").pixels
    out = renderer.render(p, target="ripple.refract").pixels
    changed = (out != color).any(axis=2) & mask
    assert changed.sum() > 50


def test_time_animates_it_at_the_preset_speed(renderer):
    moving = floating_sphere(level=0.0, speed=1.0, opacity=0.3)
    a, b = (renderer.render(moving, time=t).pixels for t in (0.0, 0.3))
    assert not np.array_equal(a, b)
    still = floating_sphere(level=0.0, speed=0.0, opacity=0.3)
    a, b = (renderer.render(still, time=t).pixels for t in (0.0, 0.3))
    assert np.array_equal(a, b)


def test_the_water_is_drawn_over(renderer):
    p = floating_sphere(level=0.0, opacity=1.0, color="#00ff00")
    mask = renderer.render(p, target="ripple.water").pixels[..., 2] > 127
    final = renderer.render(p).pixels
    assert (final[mask] == [0, 255, 0]).all()
    assert not (final[~mask] == [0, 255, 0]).all(axis=1).any()
