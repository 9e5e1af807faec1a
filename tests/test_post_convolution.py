"""The general convolution against numpy (no scipy): a correlation of the `color` target read
back with the kernel as written, clamp-to-edge borders, within 1/255; flip and normalise; and
the bad kernels through the API: a 422 naming params.kernel."""

from __future__ import annotations

import numpy as np
import pytest

from tests.helpers import preset

from .test_post_effects import assert_close, scene
from .test_post_errors import POST, locs, render


def correlate(image: np.ndarray, k: np.ndarray) -> np.ndarray:
    """out[y, x] = Σ k[i, j] · image[y + i − r, x + j − r], rows top-down, edges clamped."""
    r = len(k) // 2
    h, w = image.shape[:2]
    padded = np.pad(image, ((r, r), (r, r), (0, 0)), mode="edge")
    return sum(k[i, j] * padded[i : i + h, j : j + w] for i in range(len(k)) for j in range(len(k)))


def run(renderer, params: dict) -> tuple[np.ndarray, np.ndarray]:
    p = scene([{"technique": "convolution", "params": params}])
    color = renderer.render(p, target="color").pixels.astype(np.float64) / 255.0
    return color, renderer.render(p).pixels.astype(np.int32)


# An asymmetric kernel: a wrong orientation (rows or columns reversed) does not match.
EMBOSS = [[-2.0, -1.0, 0.0], [-1.0, 1.0, 1.0], [0.0, 1.0, 2.0]]


@pytest.mark.parametrize("addressing", ["texel_fetch", "rectangle", "normalized"])
def test_asymmetric_kernel_matches_numpy(renderer, addressing):
    color, final = run(renderer, {"kernel": EMBOSS, "bias": 0.25, "addressing": addressing})
    k = np.array(EMBOSS)
    assert_close(correlate(color, k) + 0.25, final)
    wrong = np.round(np.clip(correlate(color, k[::-1]) + 0.25, 0, 1) * 255)
    assert np.abs(wrong - final).max() > 20  # the orientation is tested, not only the sum


def test_flip_is_the_textbook_convolution(renderer):
    color, final = run(renderer, {"kernel": EMBOSS, "flip": True, "bias": 0.5})
    assert_close(correlate(color, np.array(EMBOSS)[::-1, ::-1]) + 0.5, final)


def test_a_large_normalised_kernel(renderer):
    rng = np.random.default_rng(9)
    k = rng.uniform(0.0, 1.0, (7, 7))
    color, final = run(renderer, {"kernel": k.tolist(), "normalise": True})
    assert_close(correlate(color, k / k.sum()), final)


def test_identity_kernel_is_the_image(renderer):
    k = np.zeros((5, 5))
    k[2, 2] = 1.0
    color, final = run(renderer, {"kernel": k.tolist()})
    assert np.array_equal(np.round(color * 255).astype(np.int32), final)


BAD_KERNELS = [
    ([[1, 2, 3], [4, 5, 6]], "square"),  # 2 rows of 3
    ([[1, 2], [3, 4]], "odd"),
    ([[1, 2, 3], [4, 5], [6, 7, 8]], "square"),  # a short row
    ([], "square"),
    (np.ones((17, 17)).tolist(), "at most 15"),
    ([[1, "a", 3], [4, 5, 6], [7, 8, 9]], "number"),
]


@pytest.mark.parametrize(("kernel", "word"), BAD_KERNELS)
def test_a_bad_kernel_is_a_422_naming_the_field(client, kernel, word):
    r = render(client, [{"technique": "convolution", "params": {"kernel": kernel}}])
    assert r.status_code == 422, r.text
    assert any(loc[: len(POST) + 2] == POST + ["params", "kernel"] for loc in locs(r)), locs(r)
    assert word in r.text


def test_normalising_a_zero_sum_kernel_is_refused(client):
    edge = [[0, -1, 0], [-1, 4, -1], [0, -1, 0]]
    r = render(
        client, [{"technique": "convolution", "params": {"kernel": edge, "normalise": True}}]
    )
    assert r.status_code == 422 and "sum" in r.text
    assert POST + ["params", "kernel"] in locs(r)


def test_the_kernel_default_renders(renderer):
    p = preset(size=[32, 32], post=[{"technique": "convolution"}])
    assert renderer.render(p).pixels.shape == (32, 32, 3)
