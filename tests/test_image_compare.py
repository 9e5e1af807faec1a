"""The regression's comparison (server/image_compare.py) on drawn images: what a renderer may
move passes, what a person sees fails; its pieces against brute-force computations."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from server.image_compare import (
    DEFAULT_TOLERANCE,
    Tolerance,
    compare,
    gaussian_blur,
    largest_cluster,
    shift_distance,
)

BG = (43, 47, 58)
INK = (17, 17, 17)
SHAPE = (240, 140, 60)


def canvas(size: int = 256) -> np.ndarray:
    img = np.zeros((size, size, 3), np.uint8)
    img[:] = BG
    return img


def disc(img: np.ndarray, cx: float, cy: float, r: float, colour, ink_width: float = 0.0):
    """A filled disc with an ink line of that width centred on its outline (as explicit edges
    draw a silhouette), 4x4 supersampled: an antialiased edge."""
    h, w = img.shape[:2]
    ys, xs = np.mgrid[0 : h * 4, 0 : w * 4]
    d = np.hypot((xs + 0.5) / 4 - cx, (ys + 0.5) / 4 - cy)
    half = ink_width / 2
    layers = [(d <= r + half, INK), (d <= r - half, colour)] if ink_width else [(d <= r, colour)]
    out = img.astype(np.float64)
    for mask, col in layers:
        cover = mask.reshape(h, 4, w, 4).mean(axis=(1, 3))[..., None]
        out = out * (1 - cover) + np.array(col, np.float64) * cover
    return np.rint(out).astype(np.uint8)


def test_identical_images_pass_with_zero_figures():
    img = disc(canvas(), 128, 128, 60, SHAPE, 3)
    r = compare(img, img)
    assert r.passed and r.differing == 0 and r.largest_cluster == 0 and r.lowpass_peak == 0


def test_an_edge_placed_a_fraction_of_a_pixel_apart_passes():
    a = disc(canvas(), 128, 128, 60, SHAPE, 3)
    b = disc(canvas(), 128.5, 128, 60, SHAPE, 3)  # every edge moves, by half a pixel
    plain = np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 8
    assert plain.mean() > 0.005  # the per-pixel count would fail it
    r = compare(a, b)
    assert r.passed, r.reasons


def test_a_missing_one_pixel_line_fails_however_few_pixels_it_is():
    a = disc(canvas(), 128, 128, 60, SHAPE)
    b = a.copy()
    b[30:230, 40] = (255, 255, 255)  # a white crease, 200 px of 65,536 (0.3 %)
    r = compare(a, b)
    assert r.fraction < DEFAULT_TOLERANCE.max_fraction
    assert not r.passed and "connected run" in r.reasons[0]
    assert r.largest_cluster == 200


@pytest.mark.parametrize("length", [100, 120])
def test_a_short_line_gone_fails(length):
    """A line class vanishing where it is short (a crease of 100-120 px): more than softpipe's
    largest legitimate run over every preset (56 px, bench/README.md) leaves room for another
    renderer, and no room for a line a person sees at once."""
    a = disc(canvas(), 128, 128, 90, SHAPE)
    b = a.copy()
    b[68 : 68 + length, 128] = (255, 255, 255)  # a white crease one pixel wide
    r = compare(a, b)
    assert r.lowpass_peak < DEFAULT_TOLERANCE.lowpass_peak  # too thin for the ink's mass
    assert not r.passed and r.largest_cluster == length, r.figures()


def test_a_small_patch_moved_16_levels_fails():
    a = disc(canvas(), 128, 128, 60, SHAPE)
    b = a.copy()
    b[100:112, 100:112, 1] += 16  # a 12 x 12 highlight a little brighter: 144 px
    r = compare(a, b)
    assert not r.passed, r.figures()


def test_a_line_one_pixel_wider_fails_on_the_ink_mass():
    a = disc(canvas(), 128, 128, 60, SHAPE, 3)
    b = disc(canvas(), 128, 128, 60, SHAPE, 4)
    r = compare(a, b)
    assert r.differing / r.total < 0.005  # pixel by pixel, a shift explains it ...
    assert not r.passed and all("local mean" in x for x in r.reasons)  # ... the mass does not


def test_a_colour_moved_by_16_levels_fails_and_by_3_passes():
    a = disc(canvas(), 128, 128, 60, SHAPE)
    b = disc(canvas(), 128, 128, 60, (SHAPE[0], SHAPE[1] + 16, SHAPE[2]))
    assert not compare(a, b).passed
    c = disc(canvas(), 128, 128, 60, (SHAPE[0], SHAPE[1] + 3, SHAPE[2]))
    assert compare(a, c).passed


def test_scattered_rounding_specks_pass():
    rng = np.random.default_rng(3)
    a = disc(canvas(), 128, 128, 60, SHAPE, 3)
    b = a.astype(np.int16)
    ys, xs = rng.integers(0, 256, 300), rng.integers(0, 256, 300)  # 0.46 % of the pixels
    b[ys, xs] += rng.choice([-30, 30], size=(300, 1))
    r = compare(np.clip(b, 0, 255).astype(np.uint8), a)
    assert r.passed, r.reasons


def test_a_size_mismatch_fails_naming_both_sizes():
    r = compare(canvas(32), canvas(16))
    assert not r.passed and "32x32" in r.reasons[0] and "16x16" in r.reasons[0]


def test_the_map_marks_differing_pixels_red():
    a = disc(canvas(), 128, 128, 60, SHAPE)
    b = a.copy()
    b[100, 40:60] = (255, 255, 255)
    r = compare(a, b)
    red = (r.diff_image == (255, 0, 0)).all(axis=2)
    assert red[100, 40:60].all() and red.sum() == r.differing


def _brute_shift(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    h, w = a.shape[:2]
    out = np.zeros((h, w), int)
    for y in range(h):
        for x in range(w):
            best = 0
            for p, q in ((a, b), (b, a)):
                nb = q[max(0, y - 1) : y + 2, max(0, x - 1) : x + 2].reshape(-1, 3).astype(int)
                lo, hi = nb.min(0), nb.max(0)
                v = p[y, x].astype(int)
                best = max(best, int(np.maximum(np.maximum(lo - v, v - hi), 0).max()))
            out[y, x] = best
    return out


def test_shift_distance_is_the_neighbourhood_range_rule_both_ways():
    rng = np.random.default_rng(11)
    a = rng.integers(0, 256, (9, 11, 3), dtype=np.uint8)
    b = rng.integers(0, 256, (9, 11, 3), dtype=np.uint8)
    assert (shift_distance(a, b) == _brute_shift(a, b)).all()


def _brute_largest(mask: np.ndarray) -> int:
    seen = np.zeros_like(mask)
    best = 0
    for y, x in zip(*np.nonzero(mask), strict=True):
        if seen[y, x]:
            continue
        seen[y, x] = True
        queue, size = deque([(y, x)]), 0
        while queue:
            cy, cx = queue.popleft()
            size += 1
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    ny, nx = cy + dy, cx + dx
                    inside = 0 <= ny < mask.shape[0] and 0 <= nx < mask.shape[1]
                    if inside and mask[ny, nx] and not seen[ny, nx]:
                        seen[ny, nx] = True
                        queue.append((ny, nx))
        best = max(best, size)
    return best


@pytest.mark.parametrize("density", [0.05, 0.3, 0.55])
def test_largest_cluster_matches_a_flood_fill(density):
    rng = np.random.default_rng(int(density * 100))
    mask = rng.random((40, 50)) < density
    assert largest_cluster(mask) == _brute_largest(mask)
    spiral = np.zeros((30, 30), bool)
    spiral[1, 1:29] = spiral[1:29, 28] = spiral[28, 3:29] = spiral[3:29, 3] = True
    assert largest_cluster(spiral) == _brute_largest(spiral) == int(spiral.sum())


def test_gaussian_blur_keeps_a_constant_and_the_mass():
    flat = np.full((20, 20, 1), 7.0, np.float32)
    assert np.allclose(gaussian_blur(flat, 3.0), 7.0)
    dot = np.zeros((61, 61, 1), np.float32)
    dot[30, 30] = 100.0
    blurred = gaussian_blur(dot, 3.0)
    assert abs(blurred.sum() - 100.0) < 1e-3 and blurred[30, 30, 0] == blurred.max()


def test_a_tolerance_override_names_what_is_wrong():
    t = DEFAULT_TOLERANCE.with_overrides({"max_cluster": 10, "lowpass_peak": 12.5})
    assert (t.max_cluster, t.lowpass_peak, t.channel) == (10, 12.5, 8)
    assert isinstance(t.max_cluster, int)
    with pytest.raises(ValueError, match="unknown tolerance 'clusters'"):
        DEFAULT_TOLERANCE.with_overrides({"clusters": 3})
    with pytest.raises(ValueError, match="max_fraction must be a number"):
        DEFAULT_TOLERANCE.with_overrides({"max_fraction": "lots"})
    with pytest.raises(ValueError, match="sigma must be a number"):
        Tolerance().with_overrides({"sigma": True})


@pytest.mark.parametrize(("key", "value"), [("channel", 8.7), ("max_cluster", 10.5)])
def test_a_fractional_value_for_a_whole_number_tolerance_is_refused_by_name(key, value):
    with pytest.raises(ValueError, match=f"tolerance {key} must be a whole number, not {value}"):
        DEFAULT_TOLERANCE.with_overrides({key: value})
    t = DEFAULT_TOLERANCE.with_overrides({key: 10.0})  # integral: the same as 10
    assert getattr(t, key) == 10 and isinstance(getattr(t, key), int)


@pytest.mark.parametrize("value", [float("nan"), float("inf")])
def test_a_tolerance_that_is_not_finite_is_refused(value):
    # JSON as Python reads it takes NaN and Infinity: NaN would pass every comparison.
    for key in ("channel", "max_fraction"):
        with pytest.raises(ValueError, match=f"tolerance {key} must be a finite number"):
            DEFAULT_TOLERANCE.with_overrides({key: value})
