"""Hatching: the tonal art map's construction, and the properties of the hatched
image measured on screen against figures computed here, not against goldens.

The TAM tests read the built arrays. The image tests render the orthographic unit sphere of
``helpers.ortho_sphere`` (one sample per pixel, black ink on white paper, so the ink at a pixel
is ``1 - grey``), whose normal at each pixel is known analytically, so n·l per pixel, and where
a surface point lies after a rotation of the object, are computed here in numpy. Pixels with
|n_z| <= 0.3 (near the outline) are left out. The builtin sphere has no UVs and the mesh
pipeline keeps none: every mesh is hatched through the object-space triplanar projection.

Tolerances, measured on Mesa llvmpipe (figures in the comments at each assertion).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from server.preset import Preset
from server.techniques import by_kind
from server.techniques.materials.hatching import HatchingParams, tam_spec
from server.techniques.materials.hatching_tam import TamSpec, build_tam

from .helpers import ortho_sphere

SIZE = 256
HEIGHT = 2.2  # the ortho camera's view height (helpers.ortho_sphere)
BW = {"ink_color": "#000000", "paper_color": "#ffffff"}


# -- the TAM itself ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tam():
    return build_tam(tam_spec(HatchingParams()))


def test_tam_is_deterministic_and_seeded(tam):
    again = build_tam(tam_spec(HatchingParams()))
    for a, b in zip(tam.ink, again.ink, strict=True):
        assert np.array_equal(a, b)
    other = build_tam(TamSpec(seed=2, size=64, levels=3))
    same = build_tam(TamSpec(seed=2, size=64, levels=3))
    third = build_tam(TamSpec(seed=3, size=64, levels=3))
    assert np.array_equal(other.ink[0], same.ink[0])
    assert not np.array_equal(other.ink[0], third.ink[0])


def test_tam_levels_halve_and_meet_each_tones_target(tam):
    spec = tam.spec
    assert [i.shape for i in tam.ink] == [(6, 256 >> lv, 256 >> lv) for lv in range(4)]
    for ink in tam.ink:
        means = ink.mean(axis=(1, 2))
        for mean, target in zip(means, spec.targets(), strict=True):
            # A level stops at the first stroke that reaches its target; measured overshoot
            # at most 0.011 (the coarsest level, 32 x 32, where a stroke is ~2 % of the tile).
            assert target <= mean <= target + 0.04


def test_tam_tone_nesting_is_exact(tam):
    """Every texel's ink only grows from a tone to the next darker one, at every level, and
    the threshold image gives exactly the binary images of the tones."""
    n = tam.spec.tones
    for ink, thr in zip(tam.ink, tam.threshold, strict=True):
        assert np.all(np.diff(ink, axis=0) >= 0)
        for k in range(1, n + 1):
            assert np.array_equal(thr <= k / n + 1e-6, ink[k - 1] >= 0.5), k


def _width(binary: np.ndarray) -> float:
    """Mean stroke width in texels: 2 area / perimeter, the perimeter from the 4-neighbour
    boundary count times pi / 4 (its mean over orientations), wrapping (the tile repeats)."""
    area = binary.sum()
    edges = (binary != np.roll(binary, 1, 0)).sum() + (binary != np.roll(binary, 1, 1)).sum()
    return float(2 * area / (edges * math.pi / 4))


def test_tam_strokes_keep_their_width_in_texels_at_every_level(tam):
    """The lightest tone (strokes seldom overlap) at each level: the same width in texels,
    not one halving per level as a plain mipmap's would."""
    widths = [_width(ink[0] >= 0.5) for ink in tam.ink]
    # Measured 1.36, 1.35, 1.29, 1.31 (stroke_width 1.5, binarised at 1/2).
    assert max(widths) / min(widths) < 1.15, widths
    assert all(abs(w - tam.spec.width) < 0.4 for w in widths), widths


def test_tam_cross_hatching_starts_at_its_tone():
    """Before cross_from the strokes all run along the angle: the image's gradient (across the
    strokes) points at angle + 90 only; after it, both directions."""
    t = build_tam(TamSpec(size=128, levels=3, angle=0.0, jitter=0.0, cross_from=3))

    def across(img: np.ndarray) -> tuple[float, float]:
        gy = np.abs(np.diff(img, axis=0)).sum()  # changes along v: strokes along u
        gx = np.abs(np.diff(img, axis=1)).sum()
        return float(gy), float(gx)

    gy, gx = across(t.ink[0][1])  # tone 2: horizontal strokes only
    assert gx < 0.2 * gy
    # What tone 3 adds: vertical strokes, broken where they cross tone 2's (which adds changes
    # along v: measured gy 0.34 gx).
    gy3, gx3 = across(t.ink[0][2] - t.ink[0][1])
    assert gy3 < 0.5 * gx3


def _dashes() -> tuple[int, int, bytes]:
    """A dashed stroke, 4 x 16: ink in columns 0-5 and 10-15, paper between."""
    stamp = np.zeros((4, 16), np.uint8)
    stamp[:, :6] = stamp[:, 10:] = 255
    return 4, 16, stamp.tobytes()


def test_a_users_stroke_builds_a_tam_with_the_same_guarantees():
    plain = build_tam(TamSpec(size=128, levels=3))
    dashed = build_tam(TamSpec(size=128, levels=3, stroke=_dashes()))
    assert not np.array_equal(plain.ink[0], dashed.ink[0])
    for ink, thr in zip(dashed.ink, dashed.threshold, strict=True):
        assert np.all(np.diff(ink, axis=0) >= 0)  # nesting
        for mean, target in zip(ink.mean(axis=(1, 2)), dashed.spec.targets(), strict=True):
            assert target <= mean <= target + 0.04
        for k in range(1, 7):
            assert np.array_equal(thr <= k / 6 + 1e-6, ink[k - 1] >= 0.5)
    # Dashes take more strokes for the same ink (each inks 12 of its 16 columns' length).
    assert sum(dashed.strokes) > sum(plain.strokes)


def test_stroke_image_is_read_from_uploads_and_a_faint_one_is_refused(renderer, tmp_path):
    from PIL import Image

    from server.render.image_refs import ImageError

    uploads = tmp_path / "uploads"
    uploads.mkdir(exist_ok=True)
    stroke = np.full((8, 32, 3), 255, np.uint8)
    stroke[:, :12] = stroke[:, 20:] = 0  # dashes: dark is ink
    Image.fromarray(stroke).save(uploads / "0123456789abcdef.png")
    faint = np.full((8, 32, 3), 250, np.uint8)
    Image.fromarray(faint).save(uploads / "fedcba9876543210.png")
    plain = _ink(renderer, {})
    dashed = _ink(renderer, {"stroke_image": "upload:0123456789abcdef.png"})
    assert np.abs(plain - dashed).mean() > 0.02
    with pytest.raises(ImageError) as err:
        _ink(renderer, {"stroke_image": "upload:fedcba9876543210.png"})
    assert err.value.loc == ("material", "params", "stroke_image")
    assert "mean ink" in err.value.message


def test_texture_levels_are_uploaded_as_given(gl_ctx):
    """TextureSpec.levels go to the GPU as drawn (no glGenerateMipmap), and a level of the
    wrong size is refused."""
    from server.render import raw_gl
    from server.render.gpu_cache import GpuCache
    from server.render.plan import TextureSpec

    base = np.zeros((8, 8, 4), np.uint8)
    levels = (np.full((4, 4, 4), 200, np.uint8), np.full((2, 2, 4), 17, np.uint8))
    cache = GpuCache(gl_ctx)
    try:
        tex = cache.texture(TextureSpec(base, filter="linear", wrap="repeat", levels=levels))
        for i, level in enumerate(levels, start=1):
            assert tex.read(level=i) == level.tobytes()  # an average of base would be 0
        # A texture array of two layers, its levels written through raw GL (moderngl writes an
        # array's level 0 only): each layer's level as given.
        stack = np.zeros((16, 8, 4), np.uint8)
        one = np.concatenate([np.full((4, 4, 4), 90, np.uint8), np.full((4, 4, 4), 160, np.uint8)])
        arr = cache.texture(TextureSpec(stack, "linear", "repeat", levels=(one,), layers=2))
        g = raw_gl.gl()  # moderngl reads an array's level 0 only too
        g.glActiveTexture(g.GL_TEXTURE0 + gl_ctx.default_texture_unit)
        g.glBindTexture(g.GL_TEXTURE_2D_ARRAY, arr.glo)
        g.glPixelStorei(g.GL_PACK_ALIGNMENT, 1)
        got = g.glGetTexImage(g.GL_TEXTURE_2D_ARRAY, 1, g.GL_RGBA, g.GL_UNSIGNED_BYTE)
        assert bytes(got) == one.tobytes()
    finally:
        cache.release()
    with pytest.raises(ValueError, match="mip level 1"):
        TextureSpec(base, levels=(np.zeros((3, 4, 4), np.uint8),))
    with pytest.raises(ValueError, match="layers"):
        TextureSpec(np.zeros((9, 8, 4), np.uint8), layers=2)


@pytest.mark.parametrize("mode", ["blend", "threshold"])
def test_the_inspector_shows_each_tone_at_each_level(renderer, tam, mode):
    """Target hatching.tam: tone k's level-l image in column k, row l (level 0 at the top),
    texel for texel: each cell's mean ink is that image's, from the built TAM."""
    from server.targets import available_targets

    n, levels = tam.spec.tones, tam.spec.levels
    cell = 64  # a level-0 image's every fourth texel, a level-2 image's every one
    preset = Preset.model_validate(
        {
            "size": [n * cell, levels * cell],
            "material": {"technique": "hatching", "params": {**BW, "mode": mode}},
        }
    )
    assert "hatching.tam" in available_targets(preset)
    ink = 1.0 - renderer.render(preset, target="hatching.tam").pixels.mean(axis=2) / 255.0
    for lv in range(levels):
        for k in range(1, n + 1):
            shown = ink[lv * cell : (lv + 1) * cell, (k - 1) * cell : k * cell].mean()
            if mode == "blend":
                want = tam.ink[lv][k - 1].mean()
            else:
                want = (tam.threshold[lv] <= k / n + 0.5 / 127).mean()
            # A subsample of the finer levels, and the threshold stored to 1/127 against the
            # float compared here: measured within 0.021.
            assert abs(shown - want) < 0.04, (lv, k, shown, want)


# -- the hatched image ---------------------------------------------------------------------------


def _sphere_normals(size: int = SIZE, height: float = HEIGHT):
    """Analytic normals of the unit sphere at pixel centres, top row first; mask |n_z| > 0.3."""
    c = (np.arange(size) + 0.5) / size - 0.5
    x = c[None, :] * height
    y = -c[:, None] * height
    r2 = x * x + y * y
    z = np.sqrt(np.clip(1 - r2, 0, None))
    n = np.stack(np.broadcast_arrays(x, y, z), axis=-1)
    return n, (r2 < 1) & (z > 0.3)


def _ink(
    renderer,
    params: dict,
    light=(0.0, 0.0, 1.0),
    rotation=(0.0, 0.0, 0.0),
    camera_height: float = HEIGHT,
) -> np.ndarray:
    preset = ortho_sphere({**BW, **params}, SIZE, light=light, technique="hatching")
    data = preset.model_dump(mode="json")
    data["scene"]["mesh"]["rotation"] = list(rotation)
    data["scene"]["camera"]["height"] = camera_height
    px = renderer.render(Preset.model_validate(data)).pixels.astype(np.float64)
    return 1.0 - px.mean(axis=2) / 255.0


# Praun's blend and Webb's threshold on the dominant plane (the default), and the blend on the
# three planes blended (triplanar).
CASES = {
    "blend": {"mode": "blend"},
    "threshold": {"mode": "threshold"},
    "blend-triplanar": {"mode": "blend", "projection": "blend"},
    # The builtin sphere's own UVs (u = phi / pi, v = theta / pi): a UV unit is pi object
    # units at the equator, so scale * pi tiles per UV unit is the planes' density there.
    "blend-uv": {"mode": "blend", "projection": "uv"},
    "threshold-uv": {"mode": "threshold", "projection": "uv"},
}
UV_SCALE = math.pi  # the "uv" cases' scale over the planes'


def _scaled(case: str, scale: float) -> dict:
    uv = CASES[case].get("projection") == "uv"
    return {**CASES[case], "scale": scale * (UV_SCALE if uv else 1.0)}


MODES = pytest.mark.parametrize("case", CASES)


@MODES
def test_coverage_rises_as_n_dot_l_falls(renderer, case):
    ink = _ink(renderer, _scaled(case, 0.6))
    n, mask = _sphere_normals()
    ndotl = n[..., 2]
    edges = np.linspace(0.3, 1.0, 8)
    means = [
        ink[mask & (ndotl >= lo) & (ndotl < hi)].mean()
        for lo, hi in zip(edges[:-1], edges[1:], strict=True)
    ]
    # From the darkest band to the lightest the mean ink falls at every step: measured
    # blend 0.57 .. 0.04, threshold 0.60 .. 0.04, triplanar 0.57 .. 0.04, on the UVs blend
    # 0.57 .. 0.04 and threshold 0.58 .. 0.04 (steps >= 0.05).
    assert all(a > b + 0.02 for a, b in zip(means, means[1:], strict=False)), means
    # Against the TAM's targets, (1 - n·l) * darkest at the band's middle, within 0.1
    # (measured at most 0.054 blend, 0.074 threshold, 0.036 triplanar, 0.028 blend on the UVs,
    # 0.038 threshold on the UVs).
    mids = 1.0 - (edges[:-1] + edges[1:]) / 2
    for mean, x in zip(means, mids, strict=True):
        assert abs(mean - x * 0.85) < 0.1, (means, mids)


@pytest.mark.parametrize("mode", ["blend", "threshold"])
def test_tone_bands_hatch_each_band_at_its_centre(renderer, mode):
    """tone_bands 3: the tone cut into three bands as a cel ramp does. Within a band the ink
    no longer follows n·l (its two halves alike); each band has the ink of its centre's tone."""
    ink = _ink(renderer, {"mode": mode, "scale": 0.6, "tone_bands": 3})
    n, mask = _sphere_normals()
    t = n[..., 2]
    for k in range(3):
        lo, hi = k / 3 + 0.03, (k + 1) / 3 - 0.03  # away from the band's edges
        mid = (lo + hi) / 2
        inside = mask & (t >= lo) & (t < hi)
        if inside.sum() < 2000:  # t < 0.3 is off the mask
            continue
        low, high = ink[inside & (t < mid)].mean(), ink[inside & (t >= mid)].mean()
        # Measured: halves within 0.04 of each other (0.12 apart without bands), against the
        # centre's target within 0.065 (band 0 lies off the mask).
        assert abs(low - high) < 0.06, (k, low, high)
        assert abs(ink[inside].mean() - 0.85 * (1 - (k + 0.5) / 3)) < 0.1, k


@MODES
def test_nesting_holds_on_screen(renderer, case):
    """Two lights: wherever the second makes a pixel at least as dark (computed from the
    analytic normal), its ink contains the first's."""
    l1 = np.array([0.0, 0.0, 1.0])
    l2 = np.array([0.5, 0.3, 0.81])
    l2 /= np.linalg.norm(l2)
    a = _ink(renderer, _scaled(case, 1.0), light=tuple(l1))
    b = _ink(renderer, _scaled(case, 1.0), light=tuple(l2))
    n, mask = _sphere_normals()
    x1 = 1 - np.clip(n @ l1, 0, 1)
    x2 = 1 - np.clip(n @ l2, 0, 1)
    darker = mask & (x2 >= x1 + 0.02)
    lighter = mask & (x2 <= x1 - 0.02)
    assert darker.sum() > 5000 and lighter.sum() > 5000
    # Ink may only grow (2/255 allowed for rounding): measured 0 the other way, every case.
    assert (a[darker] - b[darker]).max() <= 2 / 255
    assert (b[lighter] - a[lighter]).max() <= 2 / 255
    # ... and it does grow: strictly more ink where it is darker.
    assert b[darker].mean() > a[darker].mean() + 0.05


def _stats(ink: np.ndarray, band: np.ndarray) -> tuple[float, float]:
    binary = ink >= 0.5
    cov = float(ink[band].mean())
    # Stroke width in pixels inside the band: 2 area / perimeter (as for the TAM above).
    inner = band & np.roll(band, 1, 0) & np.roll(band, 1, 1)
    area = (binary & inner).sum()
    edges = ((binary != np.roll(binary, 1, 0)) & inner).sum()
    edges += ((binary != np.roll(binary, 1, 1)) & inner).sum()
    return cov, float(2 * area / (edges * math.pi / 4))


@MODES
def test_same_tone_at_twice_the_distance_keeps_density_and_width(renderer, case):
    """The sphere at half the size on screen (the orthographic view twice as tall, as at twice
    the distance): in the band 0.45 <= n·l < 0.6 the ink's coverage and its strokes' width in
    pixels stay, because the next mip level keeps the strokes' width in texels."""
    params = _scaled(case, 0.45)
    near = _ink(renderer, params)
    far = _ink(renderer, params, camera_height=2 * HEIGHT)
    out = []
    for ink, h in ((near, HEIGHT), (far, 2 * HEIGHT)):
        n, mask = _sphere_normals(SIZE, h)
        band = mask & (n[..., 2] >= 0.45) & (n[..., 2] < 0.6)
        out.append(_stats(ink, band))
    (c1, w1), (c2, w2) = out
    # Measured coverage 0.411 -> 0.442 (blend), 0.424 -> 0.454 (threshold), 0.417 -> 0.442
    # (triplanar), 0.426 -> 0.391 (blend, UVs), 0.420 -> 0.390 (threshold, UVs); width in px
    # 2.09 -> 2.32, 2.11 -> 2.06, 2.07 -> 2.27, 2.23 -> 2.28, 1.95 -> 2.03. Allowed: coverage
    # within 0.06, width within 25 %.
    assert abs(c1 - c2) < 0.06, out
    assert 0.75 < w2 / w1 < 1.25, out


def _rot_y(deg: float) -> np.ndarray:
    a = math.radians(deg)
    return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])


def _warp(ink_a: np.ndarray, deg_a: float, deg_b: float) -> tuple[np.ndarray, np.ndarray]:
    """Frame A's ink where each pixel of frame B's sphere was in A (the object turned about Y
    from deg_a to deg_b), bilinear; and where that is known (visible in both, off the outline)."""
    n, mask = _sphere_normals()
    q = n @ _rot_y(deg_b)  # object space: R_b^T p, as row vectors
    p_a = q @ _rot_y(deg_a).T
    ok = mask & (p_a[..., 2] > 0.3)
    col = (p_a[..., 0] / HEIGHT + 0.5) * SIZE - 0.5
    row = (0.5 - p_a[..., 1] / HEIGHT) * SIZE - 0.5
    c0 = np.clip(np.floor(col).astype(int), 0, SIZE - 2)
    r0 = np.clip(np.floor(row).astype(int), 0, SIZE - 2)
    fc, fr = np.clip(col - c0, 0, 1), np.clip(row - r0, 0, 1)
    v = (
        ink_a[r0, c0] * (1 - fc) * (1 - fr)
        + ink_a[r0, c0 + 1] * fc * (1 - fr)
        + ink_a[r0 + 1, c0] * (1 - fc) * fr
        + ink_a[r0 + 1, c0 + 1] * fc * fr
    )
    return v, ok


def _blur(img: np.ndarray) -> np.ndarray:
    """A 5-tap binomial blur each way: compares stroke positions to about a pixel."""
    k = np.array([1, 4, 6, 4, 1]) / 16
    out = img
    for axis in (0, 1):
        out = sum(w * np.roll(out, s - 2, axis) for s, w in enumerate(k))
    return out


def _turned(renderer, deg: float, case: str) -> np.ndarray:
    # Light along the turning axis: n·l of each surface point stays as the object turns.
    return _ink(renderer, _scaled(case, 1.0), light=(0.0, 1.0, 0.0), rotation=(0.0, deg, 0.0))


@MODES
def test_strokes_move_with_the_object(renderer, case):
    """The object turned 20 degrees: its strokes are where the surface points went (the image
    warped by the rotation), not where they were on screen (a "shower door")."""
    a, b = _turned(renderer, 0.0, case), _turned(renderer, 20.0, case)
    warped, ok = _warp(a, 0.0, 20.0)
    moved = np.abs(_blur(b) - _blur(np.where(ok, warped, 0)))[ok].mean()
    stayed = np.abs(_blur(b) - _blur(a))[ok].mean()
    # Measured: moved 0.031 against stayed 0.123 (blend), 0.064 against 0.162 (threshold,
    # crisp texel-sized strokes resample worse), 0.025 against 0.105 (triplanar), of ink
    # 0..1, blurred; on the sphere's UVs 0.035 against 0.131 (blend), 0.080 against 0.176
    # (threshold: the UVs crowd towards the poles, the strokes there are thinner on screen and
    # resample worse still, hence its own bound). A shower door's strokes would stay:
    # "stayed" near 0 and "moved" large.
    limit = 0.1 if case == "threshold-uv" else 0.08
    assert moved < limit and moved < stayed / 2, (moved, stayed)


@MODES
def test_turning_frames_do_not_flicker_beyond_the_motion(renderer, case):
    """Frames 3 degrees apart: after each is warped onto the next by the known rotation, what
    is left differs little, and as little at every step (no frame pops)."""
    frames = [_turned(renderer, 3.0 * i, case) for i in range(5)]
    left = []
    for i in range(4):
        warped, ok = _warp(frames[i], 3.0 * i, 3.0 * (i + 1))
        left.append(np.abs(_blur(frames[i + 1]) - _blur(np.where(ok, warped, 0)))[ok].mean())
    # Measured 0.011-0.012 (blend), 0.035-0.036 (threshold), 0.009-0.010 (triplanar) each;
    # on the UVs 0.012 (blend), 0.041-0.043 (threshold).
    assert max(left) < 0.05 and max(left) < 2 * min(left) + 0.01, left


# -- with the other techniques -------------------------------------------------------------------


def _with(renderer, key: str, entries: list[dict]) -> np.ndarray:
    preset = Preset.model_validate(
        {
            "size": [96, 96],
            "scene": {"mesh": {"source": "builtin:sphere", "detail": 24}},
            "material": {"technique": "hatching"},  # its own ink and paper colours
            key: entries,
        }
    )
    return renderer.render(preset).pixels


OTHERS = sorted((t.name, t.kind) for t in by_kind("edge") + by_kind("post"))


@pytest.mark.parametrize(("name", "kind"), OTHERS, ids=[n for n, _ in OTHERS])
def test_hatching_takes_every_edge_method_and_post_effect(renderer, name, kind):
    """Each edge and post technique at its defaults over the hatched sphere (the stencil's
    default is a blurred rectangle: hatching in a stencil area): it renders, GL reports no
    error (the fixture), and the entry changes the image."""
    key = "edges" if kind == "edge" else "post"
    plain = _with(renderer, key, [])
    # Bloom's default threshold (1.0) keeps an LDR frame as it is: one the paper passes.
    params = {"threshold": 0.5} if name == "bloom" else {}
    out = _with(renderer, key, [{"technique": name, "params": params}])
    assert out.shape == (96, 96, 3)
    assert np.abs(out.astype(int) - plain).max() > 0, name


def test_a_tone_the_strokes_cannot_reach_is_refused_not_left_short(renderer):
    """Strokes 0.5 texels wide ink a texel at most 0.75 (coverage w/2 + 1/2 at the stroke's
    centre), so a darkest tone of 0.85 cannot be drawn: the build stops with an error naming
    the tone and the parameters to change, instead of serving tones under their targets (the
    darker ones alike)."""
    spec = TamSpec(size=64, levels=3, width=0.5, darkest=0.85)
    with pytest.raises(ValueError, match=r"tone 6 of 6 .* 0\.85") as err:
        build_tam(spec)
    assert "stroke_width" in str(err.value) and "darkest" in str(err.value)
    # Through a render: an error of the preset (not of an image), at the darkest tone.
    from server.render.image_refs import ImageError, ParameterError

    with pytest.raises(ParameterError) as err2:
        _ink(renderer, {"stroke_width": 0.5, "tam_size": 64})
    assert not isinstance(err2.value, ImageError) and err2.value.kind == "preset"
    assert err2.value.loc == ("material", "params", "darkest")
    # Strokes too short for the tile: as many as a level may take fall short of the target.
    with pytest.raises(ValueError, match="length_min"):
        build_tam(TamSpec(size=512, levels=5, tones=2, length_min=0.005, length_max=0.005))


def test_the_api_answers_an_unreachable_tone_as_an_invalid_preset(client):
    """Through the worker: 422, the preset's error (not "a user image cannot be used"), at the
    darkest tone's parameter, with the reason."""
    body = {
        "size": [32, 32],
        "material": {"technique": "hatching", "params": {"stroke_width": 0.5, "tam_size": 64}},
    }
    r = client.post("/api/render", json=body)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert detail["error"] == "preset" and detail["message"] == "the preset is invalid"
    [err] = detail["errors"]
    assert err["loc"] == ["body", "material", "params", "darkest"]
    assert "stroke_width" in err["msg"] and "tone 6 of 6" in err["msg"]


def test_a_cached_tam_cannot_be_changed_under_its_key():
    """tam_textures caches by the TAM's parameters and the GPU cache by the texture's digest,
    computed once: the cached arrays are read-only, so no caller can make either key lie."""
    from server.techniques.materials.hatching import tam_textures

    spec = TamSpec(size=64, levels=3)
    blend, thresh = tam_textures(spec)
    for tex in (blend, thresh):
        for a in (tex.data, *tex.levels):
            assert not a.flags.writeable
            with pytest.raises(ValueError):
                a[0, 0, 0] = 1
    assert tam_textures(spec)[0] is blend  # the cached entry itself
