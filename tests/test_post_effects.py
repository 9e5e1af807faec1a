"""The post effects against numpy: blur (box and Gaussian, separable and single pass),
contrast, black & white and sepia, each computed in numpy from the `color` target read back and
compared with the GPU's result within 1/255."""

from __future__ import annotations

import numpy as np
import pytest

from server.render.passes.screen import pixel_projection
from server.techniques.post.blur import weights
from server.techniques.post.grayscale import LUMA
from server.techniques.post.sepia import SEPIA
from tests.helpers import preset

GOOCH = {"technique": "gooch", "params": {}}


def scene(post: list[dict], size: int = 64) -> object:
    """A Gooch teapot: smooth gradients of several hues and hard silhouettes."""
    return preset(size=[size, size], material=GOOCH, post=post)


def color_and_final(renderer, post: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    p = scene(post)
    color = renderer.render(p, target="color").pixels.astype(np.float64) / 255.0
    final = renderer.render(p).pixels.astype(np.int32)
    return color, final


def assert_close(expected: np.ndarray, final: np.ndarray) -> None:
    want = np.round(np.clip(expected, 0.0, 1.0) * 255.0).astype(np.int32)
    assert np.abs(want - final).max() <= 1


def blur_numpy(image: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Separable convolution with clamp-to-edge borders."""
    r = len(w) // 2
    padded = np.pad(image, ((0, 0), (r, r), (0, 0)), mode="edge")
    rows = sum(w[i] * padded[:, i : i + image.shape[1]] for i in range(len(w)))
    padded = np.pad(rows, ((r, r), (0, 0), (0, 0)), mode="edge")
    return sum(w[i] * padded[i : i + image.shape[0]] for i in range(len(w)))


def test_slide_projection_maps_pixels_to_ndc():
    m = pixel_projection(640, 480)
    for (x, y), ndc in [((0, 0), (-1, -1)), ((640, 480), (1, 1)), ((320, 240), (0, 0))]:
        assert np.allclose((m @ [x, y, 0, 1])[:2], ndc)


@pytest.mark.parametrize("kernel", ["box", "gaussian"])
@pytest.mark.parametrize("form", ["separable", "single_pass"])
def test_blur_matches_numpy(renderer, kernel, form):
    params = {"kernel": kernel, "form": form, "radius": 3}
    color, final = color_and_final(renderer, [{"technique": "blur", "params": params}])
    assert_close(blur_numpy(color, weights(kernel, 3)), final)
    # Not the identity: the silhouettes are softened.
    assert np.abs(final - np.round(color * 255)).max() > 20


def test_gaussian_sigma_is_a_parameter(renderer):
    params = {"kernel": "gaussian", "radius": 4, "sigma": 1.2}
    color, final = color_and_final(renderer, [{"technique": "blur", "params": params}])
    assert_close(blur_numpy(color, weights("gaussian", 4, 1.2)), final)


def test_separable_intermediate_is_a_target(renderer):
    p = scene([{"technique": "blur", "params": {"kernel": "box", "radius": 2}}])
    color = renderer.render(p, target="color").pixels.astype(np.float64) / 255.0
    horizontal = renderer.render(p, target="blur.horizontal").pixels.astype(np.int32)
    w = weights("box", 2)
    padded = np.pad(color, ((0, 0), (2, 2), (0, 0)), mode="edge")
    assert_close(sum(w[i] * padded[:, i : i + 64] for i in range(5)), horizontal)


@pytest.mark.parametrize("weights_name", ["rec601", "rec709"])
def test_grayscale_matches_numpy(renderer, weights_name):
    post = [{"technique": "grayscale", "params": {"weights": weights_name}}]
    color, final = color_and_final(renderer, post)
    y = color @ np.array(LUMA[weights_name])
    assert_close(np.repeat(y[..., None], 3, axis=2), final)


def test_sepia_matches_numpy(renderer):
    color, final = color_and_final(renderer, [{"technique": "sepia", "params": {"amount": 0.8}}])
    sepia = np.clip(color @ np.array(SEPIA).T, 0.0, 1.0)
    assert_close(color + (sepia - color) * 0.8, final)


def test_contrast_matches_numpy(renderer):
    params = {"contrast": 1.8, "pivot": 0.4, "brightness": 0.05}
    color, final = color_and_final(renderer, [{"technique": "contrast", "params": params}])
    assert_close((color - 0.4) * 1.8 + 0.4 + 0.05, final)


def test_effects_chain_in_order(renderer):
    """Each entry reads the previous one's output: sepia after black & white is sepia of grey."""
    post = [{"technique": "grayscale"}, {"technique": "sepia"}]
    color, final = color_and_final(renderer, post)
    grey = np.repeat((color @ np.array(LUMA["rec601"]))[..., None], 3, axis=2)
    grey = np.round(grey * 255) / 255  # the grey pass's 8-bit target
    assert_close(np.clip(grey @ np.array(SEPIA).T, 0, 1), final)
    p = scene(post)
    assert renderer.render(p, target="grayscale").pixels.std(axis=2).max() < 1e-9
