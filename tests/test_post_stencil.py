"""Stencil-selected effects: each effect lands exactly inside its marked area (pixel counts
equal the mask's), several stencil values select several effects in one frame, and an identity
effect through the stencil path equals the image without it."""

from __future__ import annotations

import numpy as np

from server.techniques.post.stencil import PALETTE
from tests.helpers import preset

SIZE = 64


def scene(post: list[dict]) -> object:
    return preset(size=[SIZE, SIZE], material={"technique": "gooch"}, post=post)


def stencil(areas: list[dict], **params) -> list[dict]:
    return [{"technique": "stencil", "params": {"areas": areas, **params}}]


def mask_of(renderer, p, value: int) -> np.ndarray:
    view = renderer.render(p, target="stencil.mask").pixels.astype(int)
    colour = np.round(np.array(PALETTE[(value - 1) % len(PALETTE)]) * 255)
    return (np.abs(view - colour) <= 1).all(axis=2)


def test_one_area_gets_the_effect_exactly_inside(renderer):
    p = scene(stencil([{"shape": "rect", "rect": [0.25, 0.25, 0.75, 0.75], "effect": "sepia"}]))
    color = renderer.render(p, target="color").pixels
    sepia = renderer.render(scene([{"technique": "sepia"}])).pixels
    final = renderer.render(p).pixels
    mask = mask_of(renderer, p, 1)
    assert mask.sum() == 32 * 32 and mask[16:48, 16:48].all()
    assert np.array_equal(final[mask], sepia[mask])
    assert np.array_equal(final[~mask], color[~mask])
    changed = (final != color).any(axis=2)
    assert changed.sum() > 0 and not (changed & ~mask).any()


def test_several_values_select_several_effects(renderer):
    areas = [
        {"shape": "rect", "rect": [0.0, 0.0, 0.5, 0.5], "value": 1, "effect": "sepia"},
        {"shape": "circle", "circle": [0.7, 0.7, 0.2], "value": 2, "effect": "blur"},
        {"shape": "object", "value": 3, "effect": "grayscale"},
    ]
    p = scene(stencil(areas, blur_radius=2))
    color = renderer.render(p, target="color").pixels
    full = {
        1: renderer.render(scene([{"technique": "sepia"}])).pixels,
        2: renderer.render(
            scene([{"technique": "blur", "params": {"form": "single_pass", "radius": 2}}])
        ).pixels,
        3: renderer.render(scene([{"technique": "grayscale"}])).pixels,
    }
    final = renderer.render(p).pixels
    masks = {v: mask_of(renderer, p, v) for v in (1, 2, 3)}
    # The object's area is exactly the object: where the scene is not the background.
    background = (color == color[0, 0]).all(axis=2)
    assert np.array_equal(masks[3], ~background)
    covered = np.zeros((SIZE, SIZE), bool)
    for v, mask in masks.items():
        assert mask.sum() > 50
        assert not (mask & covered).any()  # a later area overwrites: one value per pixel
        covered |= mask
        assert np.array_equal(final[mask], full[v][mask])
    assert np.array_equal(final[~covered], color[~covered])


def test_identity_through_the_stencil_is_the_image(renderer):
    areas = [
        {"shape": "rect", "rect": [0.1, 0.2, 0.6, 0.9], "value": 7, "effect": "identity"},
        {"shape": "object", "value": 200, "effect": "identity"},
    ]
    p = scene(stencil(areas))
    assert np.array_equal(renderer.render(p).pixels, renderer.render(p, target="color").pixels)


def test_water_marks_the_plane_in_front_of_the_scene(renderer):
    p = scene(stencil([{"shape": "water", "level": -0.3, "effect": "identity"}]))
    mask = mask_of(renderer, p, 1)
    assert 0 < mask.sum() < SIZE * SIZE
    assert mask[-1].all() and not mask[0].any()  # the plane fills the bottom, not the top


def test_no_area_is_a_copy(renderer):
    """An empty list marks nothing: the result is the image, the mask all unmarked (the
    schema allows it, and a user who removes the last area expects no effect, not a 500)."""
    p = scene(stencil([]))
    assert np.array_equal(renderer.render(p).pixels, renderer.render(p, target="color").pixels)
    assert not renderer.render(p, target="stencil.mask").pixels.any()


def test_an_area_runs_any_post_technique_with_its_own_params(renderer):
    """A separable blur (two passes: its horizontal pass over the whole image, its vertical one
    through the stencil) and a tone mapper in two areas: inside each, exactly the technique's
    full-screen pixels; its earlier pass is a target of its own."""
    blur = {"kernel": "box", "form": "separable", "radius": 2}
    areas = [
        {"shape": "rect", "rect": [0.0, 0.0, 0.5, 1.0], "effect": "blur", "params": blur},
        {"shape": "rect", "rect": [0.5, 0.0, 1.0, 1.0], "value": 2, "effect": "grayscale",
         "params": {"weights": "rec709"}},
    ]  # fmt: skip
    p = scene(stencil(areas))
    final = renderer.render(p).pixels
    left = renderer.render(scene([{"technique": "blur", "params": blur}])).pixels
    gray = renderer.render(scene([{"technique": "grayscale", "params": {"weights": "rec709"}}]))
    half = SIZE // 2
    assert np.array_equal(final[:, :half], left[:, :half])
    assert np.array_equal(final[:, half:], gray.pixels[:, half:])
    horizontal = renderer.render(p, target="stencil.v1.blur.horizontal").pixels
    assert horizontal.shape == (SIZE, SIZE, 3) and horizontal.any()


def test_per_pixel_effects_draw_into_the_image_in_place_with_the_same_pixels(renderer):
    """Areas whose effects read only their own pixel draw straight into the image (its own
    texture, a depth-stencil buffer beside it, glTextureBarrier between draws): no copy of
    the image; the pixels are those of the copy path, which asking for the image before the
    stencil (here the scene, 'color') keeps."""
    from server.pipeline import build_graph
    from server.render.plan import SceneInfo

    areas = [
        {"shape": "rect", "rect": [0.1, 0.1, 0.5, 0.6], "effect": "sepia"},
        {"shape": "circle", "circle": [0.6, 0.6, 0.25], "value": 2, "effect": "grayscale"},
        {"shape": "object", "value": 3, "effect": "contrast", "params": {"contrast": 2.0}},
    ]
    for hdr in ("off", "rgba16f"):
        p = preset(size=[SIZE, SIZE], material={"technique": "gooch"}, hdr=hdr,
                   post=stencil(areas))  # fmt: skip
        info = SceneInfo(1, SIZE, SIZE, texture_barrier=renderer.texture_barrier)
        node = next(n for n in build_graph(p, info, ["final"]).nodes if n.target == "stencil")
        assert node.in_place == "color" or not renderer.texture_barrier
        copied = build_graph(p, info, ["final", "color"])
        assert next(n for n in copied.needed(["final"]) if n.target == "stencil").in_place is None
        in_place = renderer.render(p)
        a = renderer.read_float(renderer.last_output)
        copy_path = renderer.render(p, keep=["color"])
        b = renderer.read_float(renderer.last_output)
        assert np.array_equal(in_place.pixels, copy_path.pixels) and np.array_equal(a, b)
        color = renderer.render(p, target="color").pixels
        assert (in_place.pixels != color).any(axis=2).mean() > 0.2  # the effects did act
