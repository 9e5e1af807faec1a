"""Consecutive per-pixel post effects run as one pass (pmndrs's EffectPass), unless a target
between them is asked for; fused and unfused give the same pixels: bit for bit on 8-bit and
rgba16f frames, within 1e-6 on rgba32f ones."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from server.targets import available_targets
from tests.helpers import preset

EFFECTS = {
    "contrast": {"contrast": 1.7, "pivot": 0.45, "brightness": 0.03},
    "grayscale": {"weights": "rec709", "amount": 0.6},
    "sepia": {"amount": 0.8},
    "tone_mapping": {"operator": "reinhard", "exposure": 0.5, "white": 3.0},
}


def chain(names: tuple[str, ...], hdr: str = "off", **changes) -> object:
    post = [{"technique": n, "params": EFFECTS[n]} for n in names]
    return preset(
        size=[80, 64],
        material={"technique": "gooch"},
        scene={"lights": [{"intensity": 2.5 if hdr != "off" else 1.0}]},
        hdr=hdr,
        post=post,
        **changes,
    )


def fused_and_unfused(renderer, p) -> tuple[object, object, np.ndarray, np.ndarray]:
    fused = renderer.render(p)
    a = renderer.read_float(renderer.last_output)
    unfused = renderer.render(p, keep=available_targets(p)[4:])  # every step asked: none fused
    b = renderer.read_float(renderer.last_output)
    return fused, unfused, a, b


ORDERS = [
    *itertools.permutations(("contrast", "grayscale", "sepia")),
    ("sepia", "contrast", "sepia", "grayscale", "contrast"),  # repeats, each its own params
    ("contrast", "tone_mapping", "sepia"),
]


@pytest.mark.parametrize("names", ORDERS, ids="+".join)
def test_a_chain_is_one_pass_with_the_same_pixels_on_an_8_bit_frame(renderer, names):
    fused, unfused, a, b = fused_and_unfused(renderer, chain(names))
    passes = [t["name"] for t in fused.passes]
    assert passes[-1] == "+".join(n if i == names.index(n) else f"{n}-{names[:i].count(n) + 1}"
                                  for i, n in enumerate(names))  # fmt: skip
    assert len(unfused.passes) == 1 + len(names)  # the scene and each effect
    assert np.array_equal(fused.pixels, unfused.pixels)
    assert np.array_equal(a, b)


@pytest.mark.parametrize("hdr", ["rgba16f", "rgba32f"])
def test_fused_keeps_float_frames(renderer, hdr):
    names = ("contrast", "sepia", "grayscale", "tone_mapping")
    _, _, a, b = fused_and_unfused(renderer, chain(names, hdr=hdr))
    if hdr == "rgba16f":
        assert np.array_equal(a, b)  # the half-float rounding between steps, as stored
    else:
        assert np.abs(a - b).max() <= 1e-6


def test_an_asked_intermediate_splits_the_run_and_is_what_it_was(renderer):
    p = chain(("contrast", "grayscale", "sepia"))
    alone = renderer.render(chain(("contrast",)), target="contrast").pixels
    frame = renderer.render(p, target="contrast")
    assert np.array_equal(frame.pixels, alone)
    assert [t["name"] for t in frame.passes] == ["color", "contrast"]
    # Asking the middle one: contrast+grayscale fused up to it, sepia after is not run.
    frame = renderer.render(p, target="grayscale")
    assert [t["name"] for t in frame.passes] == ["color", "contrast+grayscale"]


def test_an_edited_effect_runs_as_written(renderer):
    """A preset that overrides an effect's shader keeps that effect's own pass (the user's
    GLSL), and the pixels follow the edit."""
    from server.config import REPO_ROOT

    source = (REPO_ROOT / "shaders" / "post" / "sepia.frag").read_text()
    edited = source.replace("frag_color = sepia_effect(", "frag_color = vec4(1.0) - sepia_effect(")
    p = chain(("contrast", "sepia"), shaders={"post/sepia.frag": edited})
    frame = renderer.render(p)
    assert [t["name"] for t in frame.passes] == ["color", "contrast", "sepia"]
    plain = renderer.render(chain(("contrast", "sepia"))).pixels
    assert np.array_equal(frame.pixels, 255 - plain)


def test_the_half_float_rounding_is_probed_from_the_driver(renderer):
    """llvmpipe stores a float into RGBA16F truncated toward zero (GPUs usually round to
    nearest): what the fused pass must imitate between effects on an rgba16f frame."""
    assert renderer.half_rounding in ("nearest", "zero")
    if "llvmpipe" in renderer.ctx.info["GL_RENDERER"]:
        assert renderer.half_rounding == "zero"
