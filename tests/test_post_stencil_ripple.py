"""The ripple as a stencil-selected effect: it changes pixels only
inside its area, zero amplitude is the identity, it moves with time, and its area-aware fix
keeps the lecture's artefact out: with it no pixel of the object's area takes the colour
around the object; without it that colour bleeds in at the silhouette."""

from __future__ import annotations

import numpy as np

from tests.helpers import preset

SIZE = 64
GREEN = np.array([0, 255, 0])  # the background: a colour the Gooch teapot never has


def scene(area: dict, **params) -> object:
    stencil = {"technique": "stencil", "params": {"areas": [area], **params}}
    return preset(
        size=[SIZE, SIZE],
        scene={"background": "#00ff00"},
        material={"technique": "gooch"},
        post=[stencil],
    )


def ripple_on(shape: dict, **params) -> object:
    return scene({**shape, "value": 3, "effect": "ripple"}, ripple_amplitude=4.0, **params)


OBJECT = {"shape": "object"}
RECT = {"shape": "rect", "rect": [0.25, 0.25, 0.75, 0.75]}


def test_ripple_changes_only_its_area(renderer):
    p = ripple_on(RECT)
    color = renderer.render(p, target="color").pixels
    final = renderer.render(p, keep=("stencil.mask",)).pixels
    inside = np.zeros((SIZE, SIZE), bool)
    inside[16:48, 16:48] = True
    changed = (final != color).any(axis=2)
    assert changed[inside].sum() > 50 and not changed[~inside].any()
    # The mask's alpha holds the value itself, 0 where unmarked (what the fix reads).
    alpha = renderer.read_float(renderer.last_targets["stencil.mask"])[..., 3] * 255.0
    assert np.array_equal(np.round(alpha), np.where(inside, 3.0, 0.0))


def test_zero_amplitude_is_the_identity(renderer):
    p = scene({**RECT, "effect": "ripple"}, ripple_amplitude=0.0)
    assert np.array_equal(renderer.render(p).pixels, renderer.render(p, target="color").pixels)


def test_ripple_moves_with_time(renderer):
    p = ripple_on(OBJECT, ripple_speed=1.0)
    assert not np.array_equal(renderer.render(p).pixels, renderer.render(p, time=0.25).pixels)
    still = ripple_on(OBJECT, ripple_speed=0.0)
    assert np.array_equal(renderer.render(still).pixels, renderer.render(still, time=0.25).pixels)


def green_in_object(renderer, p) -> tuple[int, int]:
    color = renderer.render(p, target="color").pixels
    area = ~(color == GREEN).all(axis=2)
    final = renderer.render(p).pixels
    return int(((final == GREEN).all(axis=2) & area).sum()), int(area.sum())


def test_area_aware_fix_keeps_the_surroundings_out(renderer):
    artefact, area = green_in_object(renderer, ripple_on(OBJECT, ripple_area_aware=False))
    fixed, _ = green_in_object(renderer, ripple_on(OBJECT, ripple_area_aware=True))
    assert area > 500
    assert artefact > 10  # the background bleeds into the ripples at the silhouette
    assert fixed == 0


def test_rectangles_and_discs_need_no_gbuffer():
    """The G-buffer pass is a whole mesh draw: the stencil path asks for it only where an area
    reads depth (the object, the water), or a 10% area would cost more than the full screen."""
    from server.pipeline import build_graph
    from server.render.plan import SceneInfo

    def runs_gbuffer(p: object) -> bool:
        graph = build_graph(p, SceneInfo(1, SIZE, SIZE))  # type: ignore[arg-type]
        # A single-sampled scene pass may write it (its node's attached target).
        return "gbuffer" in {t for n in graph.needed(["final"]) for t in n.makes()}

    flat = [{"shape": "rect", "effect": "sepia"}, {"shape": "circle", "value": 2}]
    assert not runs_gbuffer(scene(*flat[:1]))
    assert not runs_gbuffer(preset(post=[{"technique": "stencil", "params": {"areas": flat}}]))
    assert runs_gbuffer(ripple_on(OBJECT))
