"""The 2D shockwave (geeks3d 2009) against numpy: the ring's displacement per pixel from the
`color` target read back, its growth with u_time, its start and period; and the same effect
through a stencil area, drawn by the one technique module (no second copy)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.helpers import preset

W, H = 96, 72  # not square: the aspect switch shows


def shock(**params) -> dict:
    return {"technique": "shockwave", "params": {"center": [0.45, 0.55], **params}}


def scene(post: list[dict]) -> object:
    """A Gooch teapot: gradients of several hues and hard silhouettes to displace."""
    return preset(size=[W, H], material={"technique": "gooch"}, post=post)


def numpy_shockwave(
    image: np.ndarray,
    center: tuple[float, float],
    shape: tuple[float, float, float],
    t: float,
    round_: bool = False,
) -> np.ndarray:
    """The tutorial's formula over GL's texture coordinates (origin bottom-left), float32 as
    the GPU computes it, sampling the nearest texel clamped to the edge."""
    f = np.float32
    a, b, w = (f(v) for v in shape)
    h, wd = image.shape[:2]
    px, py = np.meshgrid(np.arange(wd, dtype=f) + f(0.5), np.arange(h, dtype=f) + f(0.5))
    res = np.array([wd, h], dtype=f)
    uv = np.stack([px, py], axis=-1) / res
    c = np.array([center[0], 1.0 - center[1]], dtype=f)
    scale = np.array([wd / h, 1.0] if round_ else [1.0, 1.0], dtype=f)
    offset = (uv - c) * scale
    d = np.linalg.norm(offset, axis=-1).astype(f)
    delta = d - f(t)
    ring = (np.abs(delta) <= w) & (d > 1e-6)
    s = f(1) - np.abs(a * delta) ** b
    safe = np.where(d > 0, d, f(1))[..., None]
    moved = uv + offset / safe / scale * (delta * s)[..., None]
    uv = np.where(ring[..., None], moved, uv)
    texel = np.clip(np.floor(uv * res).astype(int), 0, [wd - 1, h - 1])
    flipped = image[::-1]  # row 0 at the bottom, as GL's
    return flipped[texel[..., 1], texel[..., 0]][::-1]


def color_and(renderer, post: list[dict], time: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    p = scene(post)
    return renderer.render(p, target="color").pixels, renderer.render(p, time=time).pixels


def matches(expected: np.ndarray, got: np.ndarray) -> float:
    return float((expected == got).all(axis=2).mean())


@pytest.mark.parametrize("addressing", ["texel_fetch", "rectangle", "normalized"])
@pytest.mark.parametrize("round_", [False, True])
def test_the_ring_moves_each_pixel_as_the_formula_says(renderer, addressing, round_):
    params = {"speed": 0.5, "start": -0.5, "period": 0.0, "round": round_}
    color, final = color_and(renderer, [shock(addressing=addressing, **params)])
    want = numpy_shockwave(color, (0.45, 0.55), (10.0, 0.8, 0.1), 0.25, round_)
    assert (want != color).any(axis=2).sum() > 100  # the ring crosses the teapot's edges
    # float32 on both sides: only a texel boundary hit within rounding may differ.
    assert matches(want, final) > 0.998


def test_the_ring_grows_with_time_from_its_start_and_repeats(renderer):
    params = {"speed": 0.4, "start": 1.0, "period": 2.0}
    color, before = color_and(renderer, [shock(**params)], time=0.5)
    assert np.array_equal(before, color)  # not started: no ring
    _, now = color_and(renderer, [shock(**params)], time=1.6)
    want = numpy_shockwave(color, (0.45, 0.55), (10.0, 0.8, 0.1), 0.4 * 0.6)
    assert matches(want, now) > 0.998
    _, later = color_and(renderer, [shock(**params)], time=3.6)  # one period on
    assert np.array_equal(later, now)


def test_in_a_stencil_area_it_is_the_same_effect(renderer):
    """A disc of shockwave through the stencil: inside, the full-screen shockwave's pixels;
    outside, the image untouched. The area's effect is the technique itself, its params its
    own."""
    params = {"speed": 0.5, "start": -0.5, "period": 0.0}
    color, full = color_and(renderer, [shock(**params)])
    area = {
        "shape": "circle",
        "circle": [0.45, 0.55, 0.3],
        "effect": "shockwave",
        "params": shock(**params)["params"],
    }
    stencil = renderer.render(
        scene([{"technique": "stencil", "params": {"areas": [area]}}]), keep=("stencil.mask",)
    ).pixels
    inside = renderer.read_float(renderer.last_targets["stencil.mask"])[..., 3] > 0
    assert inside.sum() > 1000 and (~inside).sum() > 1000
    assert np.array_equal(stencil[inside], full[inside])
    assert np.array_equal(stencil[~inside], color[~inside])
    assert not np.array_equal(full[inside], color[inside])


def test_bad_parameters_name_the_field(client):
    r = client.post("/api/render", json={"post": [shock(center=[1.5, 0.5])]})
    assert r.status_code == 422
    assert "center" in r.text
    area = {"shape": "rect", "effect": "shockwave", "params": {"width": 5}}
    r = client.post(
        "/api/render",
        json={"post": [{"technique": "stencil", "params": {"areas": [area]}}]},
    )
    assert r.status_code == 422
    assert "params.width" in r.text
