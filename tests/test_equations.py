"""The material techniques against their published equations, evaluated independently here.

Each test renders the orthographic unit sphere of ``helpers.ortho_sphere`` (128 x 128, one sample
per pixel, so each pixel is shaded at its centre), where the normal at every pixel is known
analytically, and compares chosen pixels with the technique's equation written again in numpy
from the paper (not by importing the technique's code; lookup textures are rebuilt here from
the parameters, texel by texel, and sampled the way GL samples them).

Pixels used: |n_z| > 0.2 (away from the silhouette, where interpolated normals are least
accurate and the rasteriser's coverage of the tessellated outline differs from the analytic
disc), and, for thresholded styles, only pixels whose class (tone band, texel) is the same at
every point within 1.5 px of the pixel centre.

Tolerances, in 8-bit levels (of 255), measured on Mesa llvmpipe (LLVM 15, Mesa 22.3):

- thresholded styles (cel's modes, NEAREST lookups): exact colours expected; tolerance 1 level
  (the colours are written from 8-bit values, 1 covers the float round trip). Measured: 0.
- smooth terms: 3 levels. Measured maxima: X-toon 1.0 (all three D modes, LINEAR, through a
  64 x 32 map whose red and green grow by 4 and 8 levels a texel), TF2 1.05 (all terms and each
  alone), Gooch 0.54 (1.0 with the highlight). What the budget covers: 0.5 for the final
  rounding; 0.5 for 8-bit texels (ramps and maps rebuilt here are quantised the same way, so
  this mostly cancels); the normals: on this 128-ring sphere the interpolated normal differs
  from the analytic one by at most 6e-4 per component and the interpolated per-vertex n·l by
  5e-4 (measured with a shader override writing 100x the difference), which moves n·l, n·v and
  v·r by the same order, well under a level even through the steepest terms tested (a
  k_spec = 16 highlight, D = (n·v)^1.5 read through a 64-texel map); and GL's filtering weights.
  3 leaves room for another rasteriser (a GPU's filtering and interpolation precision differ)
  while a wrong transcription (an exponent, a missing "1 -", a missing clamp, swapped cube
  faces, warm and cool swapped) is off by far more: each of those was tried and fails.

Per-vertex lighting is not analytic (n·l is interpolated between vertices); the cel test only
checks that it differs little from per-fragment lighting on this fine sphere.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from server.pipeline import build_graph
from server.render.renderer import Renderer
from server.schema_types import rgb

from .conftest import SHADERS
from .helpers import ortho_sphere

SIZE = 128
LIGHT = np.array([0.3, 0.5, 0.81]) / np.linalg.norm([0.3, 0.5, 0.81])
V = np.array([0.0, 0.0, 1.0])  # orthographic camera looking down -Z
SMOOTH_TOL = 3.0
EXACT_TOL = 1.0
# Sample points on two circles (0.75 and 1.5 px) around a pixel centre: a class boundary within
# 1.5 px of the centre puts at least one of them on the other side.
RING = [(r * np.cos(a), r * np.sin(a)) for r in (0.75, 1.5) for a in np.linspace(0, 2 * np.pi, 12)]


# -- the analytic sphere ---------------------------------------------------------------------


def normals(dx: float = 0.0, dy: float = 0.0) -> np.ndarray:
    """(H, W, 3) unit normals at pixel centres shifted by (dx, dy) pixels; NaN off the sphere."""
    c = np.arange(SIZE) + 0.5
    px = ((c[None, :] + dx) / SIZE * 2 - 1) * 1.1
    py = (1 - (c[:, None] + dy) / SIZE * 2) * 1.1
    px, py = np.broadcast_arrays(px, py)
    with np.errstate(invalid="ignore"):
        nz = np.sqrt(1 - px**2 - py**2)
    return np.stack([px, py, nz], axis=-1)


N = normals()
INSIDE = np.nan_to_num(N[..., 2], nan=0.0) > 0.2


def stable(classify) -> np.ndarray:
    """Pixels inside whose class, classify(normals), is the same all around the centre."""
    centre = classify(N)
    ok = INSIDE.copy()
    for dx, dy in RING:
        ok &= classify(normals(dx, dy)) == centre
    return ok


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=-1)


def reflect_l(n: np.ndarray, light: np.ndarray) -> np.ndarray:
    """r = reflect(-l, n) = 2 (n·l) n - l."""
    return 2 * dot(n, light)[..., None] * n - light


def error(image: np.ndarray, expected: np.ndarray, mask: np.ndarray) -> float:
    """Largest channel difference, in levels, between a render and 0..1 expected colours."""
    want = np.clip(expected, 0.0, 1.0) * 255.0
    assert mask.sum() > 500, "too few pixels to compare"
    return float(np.abs(image[mask].astype(np.float64) - want[mask]).max())


# -- GL's texture sampling, for lookups rebuilt from parameters --------------------------------


def texel_coords(u: np.ndarray, size: int, linear: bool):
    """Texel indices and weights GL uses at normalised coordinate u (CLAMP_TO_EDGE)."""
    if not linear:
        i = np.clip(np.floor(u * size), 0, size - 1).astype(int)
        return i, i, np.zeros_like(u)
    s = u * size - 0.5
    i0 = np.floor(s)
    f = s - i0
    i0 = i0.astype(int)
    return np.clip(i0, 0, size - 1), np.clip(i0 + 1, 0, size - 1), f


def sample_1d(texels: np.ndarray, u: np.ndarray, linear: bool) -> np.ndarray:
    """texels (W, 3) in 0..1 (as uploaded, 8-bit), u any shape -> (..., 3)."""
    i0, i1, f = texel_coords(u, len(texels), linear)
    return texels[i0] * (1 - f[..., None]) + texels[i1] * f[..., None]


def sample_2d(texels: np.ndarray, u: np.ndarray, v: np.ndarray, linear: bool) -> np.ndarray:
    """texels (H, W, 3), row 0 at t = 0."""
    h, w = texels.shape[:2]
    x0, x1, fx = texel_coords(u, w, linear)
    y0, y1, fy = texel_coords(v, h, linear)
    fx, fy = fx[..., None], fy[..., None]
    top = texels[y1, x0] * (1 - fx) + texels[y1, x1] * fx
    bottom = texels[y0, x0] * (1 - fx) + texels[y0, x1] * fx
    return bottom * (1 - fy) + top * fy


def as_texels(colors: np.ndarray) -> np.ndarray:
    """0..1 colours quantised to the 8-bit texels they are uploaded as."""
    return np.round(np.clip(colors, 0, 1) * 255.0) / 255.0


def interp_stops(stops: list[tuple[float, str]], x: np.ndarray) -> np.ndarray:
    """A piecewise-linear gradient through (position, colour) stops (distinct positions)."""
    pos = [p for p, _ in stops]
    cols = np.array([rgb(c) for _, c in stops])
    return np.stack([np.interp(x, pos, cols[:, k]) for k in range(3)], axis=-1)


def render(renderer, technique: str, params: dict, **scene) -> np.ndarray:
    return renderer.render(ortho_sphere(params, SIZE, technique=technique, **scene)).pixels


# -- cel ---------------------------------------------------------------------------------------

CEL = {"lit_color": "#f08c3c", "shadow_color": "#7a3a22", "highlight_color": "#fff4dc"}
LIT, SHADOW, HIGH = (np.array(rgb(CEL[k])) for k in CEL)


def key_tone(n: np.ndarray) -> np.ndarray:
    return np.clip(np.nan_to_num(dot(n, LIGHT)), 0.0, 1.0)


def test_cel_single_tone(renderer):
    img = render(renderer, "cel", {"mode": "single", **CEL})
    assert error(img, np.broadcast_to(LIT, N.shape), INSIDE) <= EXACT_TOL  # measured 0


@pytest.mark.parametrize("method", ["conditional", "texture"])
def test_cel_two_tone(renderer, method):
    params = {"mode": "two_tone", "method": method, "lighting": "per_fragment", **CEL}
    params |= {"threshold": 0.45, "texture_size": 256}
    img = render(renderer, "cel", params)
    if method == "conditional":

        def classify(n):
            return key_tone(n) >= 0.45
    else:
        # The 1D texture: texel i (of 256) is lit when its centre (i + 0.5)/256 is >= threshold.
        def classify(n):
            i = np.minimum(np.floor(key_tone(n) * 256), 255)
            return (i + 0.5) / 256 >= 0.45

    expected = np.where(classify(N)[..., None], LIT, SHADOW)
    assert error(img, expected, stable(classify)) <= EXACT_TOL  # measured 0


@pytest.mark.parametrize("method", ["conditional", "texture"])
def test_cel_three_tone(renderer, method):
    params = {"mode": "three_tone", "method": method, "lighting": "per_fragment", **CEL}
    params |= {"threshold": 0.4, "highlight_threshold": 0.9}

    def classify(n):
        t = key_tone(n)
        if method == "texture":
            t = (np.minimum(np.floor(t * 256), 255) + 0.5) / 256
        return np.where(t >= 0.9, 2, np.where(t >= 0.4, 1, 0))

    img = render(renderer, "cel", params)
    expected = np.stack([SHADOW, LIT, HIGH])[classify(N)]
    mask = stable(classify)
    assert (classify(N)[mask] == 2).sum() > 50  # the highlight is really checked
    assert error(img, expected, mask) <= EXACT_TOL  # measured 0


def test_cel_lake_ramp(renderer):
    # Lake et al.: 16 texels, the lower half shadow, the top one highlight, NEAREST, centres.
    params = {"mode": "lake_ramp", "lighting": "per_fragment", "ramp_texels": 16, **CEL}
    params |= {"highlight_texels": 1, "ramp_filter": "nearest", "texel_centres": True}

    def classify(n):
        i = np.minimum(np.floor(key_tone(n) * 16), 15)
        return np.where(i >= 15, 2, np.where(i >= 8, 1, 0))

    img = render(renderer, "cel", params)
    mask = stable(classify)
    assert (classify(N)[mask] == 2).sum() > 20
    expected = np.stack([SHADOW, LIT, HIGH])[classify(N)]
    assert error(img, expected, mask) <= EXACT_TOL  # measured 0


def test_cel_per_vertex_is_close_to_per_fragment_on_a_fine_sphere(renderer):
    params = {"mode": "two_tone", **CEL, "threshold": 0.45}
    vertex = render(renderer, "cel", {**params, "lighting": "per_vertex"})
    fragment = render(renderer, "cel", {**params, "lighting": "per_fragment"})
    differ = (vertex != fragment).any(axis=-1) & INSIDE
    # Only pixels along the tone boundary may flip; measured: none at all on this sphere.
    assert differ.sum() <= 0.01 * INSIDE.sum()
    assert not (differ & stable(lambda n: key_tone(n) >= 0.45)).any()
    # ... while on a coarse sphere the interpolated n·l visibly moves the boundary.
    coarse = {"mesh": {"source": "builtin:sphere", "detail": 6}}
    vertex = render(renderer, "cel", {**params, "lighting": "per_vertex"}, **coarse)
    fragment = render(renderer, "cel", {**params, "lighting": "per_fragment"}, **coarse)
    assert (vertex != fragment).any(axis=-1).sum() > 20


# -- X-toon ------------------------------------------------------------------------------------

# (width, height) of the test tone maps: a fine one for LINEAR, a coarse one for NEAREST, whose
# texels are large enough on a 128-pixel sphere for most pixels to be away from a texel edge.
TONE_MAPS = {"coords": (64, 32), "coarse": (8, 6)}


def coords_picture(w: int, h: int, top_down: bool) -> np.ndarray:
    """Red grows with tone (left to right), green with D, blue with both; 0..1 floats."""
    i = np.arange(w)[None, :] / (w - 1)
    j = np.arange(h)[:, None] / (h - 1)
    if top_down:
        j = j[::-1]  # the picture's top row is D = 1
    i, j = np.broadcast_arrays(i, j)
    return np.stack([i, j, 0.2 + 0.6 * i * j], axis=-1)


@pytest.fixture
def textured(gl_ctx, tmp_path: Path):
    """A renderer whose textures folder holds the test tone maps (PNG pictures, top row D = 1)."""
    folder = tmp_path / "textures"
    folder.mkdir()
    for name, (w, h) in TONE_MAPS.items():
        picture = np.round(coords_picture(w, h, top_down=True) * 255).astype(np.uint8)
        Image.fromarray(picture).save(folder / f"{name}.png")
    r = Renderer(
        gl_ctx,
        SHADERS,
        tmp_path / "meshes",
        tmp_path / "uploads",
        textures_dir=folder,
        planner=build_graph,
    )
    yield r
    assert gl_ctx.error == "GL_NO_ERROR"
    r.cache.release()


def tone_map_texels(name: str) -> np.ndarray:
    """A test map as GL holds it: row 0 is D = 0 (the picture flipped)."""
    return as_texels(coords_picture(*TONE_MAPS[name], top_down=False))


def xtoon_detail(mode: str, n: np.ndarray, s: float, z_min: float, z_max: float) -> np.ndarray:
    if mode == "orientation":  # D = (n·v)^s
        d = np.maximum(dot(n, V), 0.0) ** s
    elif mode == "highlight":  # D = (r·v)^s
        d = np.maximum(dot(reflect_l(n, LIGHT), V), 0.0) ** s
    else:  # D = 1 - log(z / z_min) / log(z_max / z_min), z the view depth
        z = 5.0 - n[..., 2]  # the eye is at z = 5; on the unit sphere the point is n
        d = 1 - np.log(z / z_min) / np.log(z_max / z_min)
    return np.clip(np.nan_to_num(d), 0.0, 1.0)


XTOON_CASES = [
    ("orientation", 1.5, 2.5, 5.0),
    ("depth", 1.0, 4.1, 5.05),  # the visible hemisphere spans view depths 4..5
    ("highlight", 4.0, 2.5, 5.0),
]


@pytest.mark.parametrize(("mode", "s", "z_min", "z_max"), XTOON_CASES)
def test_xtoon_linear(textured, mode, s, z_min, z_max):
    params = {"detail": mode, "detail_exponent": s, "z_min": z_min, "z_max": z_max}
    params |= {"tone_map": "image", "image": "file:coords.png", "filter": "linear"}
    img = render(textured, "xtoon", params)
    d = xtoon_detail(mode, N, s, z_min, z_max)
    expected = sample_2d(tone_map_texels("coords"), key_tone(N), d, linear=True)
    # measured: orientation 0.99, depth 1.0, highlight 0.96 levels
    assert error(img, expected, INSIDE) <= SMOOTH_TOL


@pytest.mark.parametrize(("mode", "s", "z_min", "z_max"), XTOON_CASES)
def test_xtoon_nearest(textured, mode, s, z_min, z_max):
    params = {"detail": mode, "detail_exponent": s, "z_min": z_min, "z_max": z_max}
    params |= {"tone_map": "image", "image": "file:coarse.png", "filter": "nearest"}
    img = render(textured, "xtoon", params)
    w, h = TONE_MAPS["coarse"]

    def classify(n):
        x = np.minimum(np.floor(key_tone(n) * w), w - 1)
        y = np.minimum(np.floor(xtoon_detail(mode, n, s, z_min, z_max) * h), h - 1)
        return x * h + y

    d = xtoon_detail(mode, N, s, z_min, z_max)
    expected = sample_2d(tone_map_texels("coarse"), key_tone(N), d, linear=False)
    assert error(img, expected, stable(classify)) <= EXACT_TOL  # measured 0


def test_xtoon_builtin_map_reads_like_its_picture(textured, tmp_path):
    """A generated map and the same map saved as a PNG (top row = D 1) render alike: the
    picture-reads-like-a-plot convention holds for both sources."""
    from server.techniques.materials.tonemaps import tonemap_data

    picture = tonemap_data("backlight")[::-1]
    Image.fromarray(picture).save(tmp_path / "textures" / "backlight.png")
    by_name = render(textured, "xtoon", {"tone_map": "backlight"})
    by_file = render(textured, "xtoon", {"tone_map": "image", "image": "file:backlight.png"})
    assert np.array_equal(by_name, by_file)


# -- TF2 ---------------------------------------------------------------------------------------

TF2_LIGHTS = [
    {"direction": [0.3, 0.5, 0.81], "color": "#fff2d9"},
    {"direction": [-0.7, 0.2, -0.3], "color": "#6680cc"},  # a blue rim light from behind left
]
TF2_WARP = [(0.0, "#1a0d33"), (0.45, "#8c4d3f"), (1.0, "#f2f2e6")]
TF2_CUBE = {
    "pos_x": "#331a1a",
    "neg_x": "#1a331a",
    "pos_y": "#4d4d66",
    "neg_y": "#261a0d",
    "pos_z": "#1a1a40",
    "neg_z": "#0d0d0d",
}
TF2_PARAMS = {
    "k_d": "#d9734d",
    "ambient": TF2_CUBE,
    "warp_ramp": "stops",
    "warp_stops": [{"position": p, "color": c} for p, c in TF2_WARP],
    "warp_filter": "linear",
    "warp_size": 256,
    "alpha": 0.6,
    "beta": 0.4,
    "gamma": 1.5,
    "k_s": "#e6e6ff",
    "f_s": 0.7,
    "k_spec": 16.0,
    "k_r": 1.2,
    "k_rim": 2.0,
    "up": [0.0, 1.0, 0.0],
}


def ambient_cube(d: np.ndarray) -> np.ndarray:
    """a(d) = d.x² C[±x] + d.y² C[±y] + d.z² C[±z] (Source SDK form)."""
    c = {k: np.array(rgb(v)) for k, v in TF2_CUBE.items()}
    out = np.zeros(d.shape)
    for axis, name in enumerate("xyz"):
        side = np.where((d[..., axis] < 0)[..., None], c[f"neg_{name}"], c[f"pos_{name}"])
        out += d[..., axis, None] ** 2 * side
    return out


def tf2_terms(n: np.ndarray, p: dict) -> dict[str, np.ndarray]:
    """Each term of the TF2 equation, from the paper, for the parameters p."""
    kd, ks = np.array(rgb(p["k_d"])), np.array(rgb(p["k_s"]))
    x = np.arange(p["warp_size"]) / (p["warp_size"] - 1)  # linear: texel i holds w(i/(W-1))
    warp = as_texels(interp_stops(TF2_WARP, x))
    u_of = lambda x: (x * (p["warp_size"] - 1) + 0.5) / p["warp_size"]  # noqa: E731
    nv = np.clip(dot(n, V), 0.0, 1.0)
    f_r = (1 - nv) ** 4
    diffuse = np.zeros(n.shape)
    spec = np.zeros(n.shape)
    rim = np.zeros(n.shape)
    both = np.zeros(n.shape)
    for light in TF2_LIGHTS:
        l_i = np.array(light["direction"]) / np.linalg.norm(light["direction"])
        c_i = np.array(rgb(light["color"]))
        h = np.maximum(p["alpha"] * dot(n, l_i) + p["beta"], 0.0) ** p["gamma"]
        diffuse += c_i * sample_1d(warp, u_of(np.clip(h, 0, 1)), linear=True)
        vr = np.maximum(dot(V, reflect_l(n, l_i)), 0.0)
        s_i = p["f_s"] * vr ** p["k_spec"]
        r_i = f_r * p["k_r"] * vr ** p["k_rim"]
        spec += ks * c_i * s_i[..., None]
        rim += ks * c_i * r_i[..., None]
        s_on = s_i if p.get("specular_term", True) else 0.0
        r_on = r_i if p.get("rim_term", True) else 0.0
        both += ks * c_i * np.maximum(s_on, r_on)[..., None]
    up = np.array(p["up"]) / np.linalg.norm(p["up"])
    vv = np.broadcast_to(V, n.shape)
    return {
        "ambient": kd * ambient_cube(n),
        "diffuse_warp": kd * diffuse,
        "specular": spec,
        "rim": rim,
        "up_rim": (np.maximum(dot(n, up), 0.0) * f_r * p["k_r"])[..., None] * ambient_cube(vv),
        "view": both,
    }


def tf2_render(renderer, params: dict) -> np.ndarray:
    return render(renderer, "tf2", params, lights=TF2_LIGHTS)


def test_tf2_all_terms(renderer):
    img = tf2_render(renderer, TF2_PARAMS)
    t = tf2_terms(np.nan_to_num(N), TF2_PARAMS)
    expected = t["ambient"] + t["diffuse_warp"] + t["view"] + t["up_rim"]
    assert error(img, expected, INSIDE) <= SMOOTH_TOL  # measured 1.01


@pytest.mark.parametrize("term", ["ambient", "diffuse_warp", "specular", "rim", "up_rim"])
def test_tf2_each_term_alone(renderer, term):
    # The debug view shows its term even where that term's switch is off.
    switch = "diffuse_term" if term == "diffuse_warp" else f"{term}_term"
    params = {**TF2_PARAMS, "debug": term, switch: False}
    img = tf2_render(renderer, params)
    expected = tf2_terms(np.nan_to_num(N), TF2_PARAMS)[term]
    assert error(img, expected, INSIDE) <= SMOOTH_TOL  # measured 0.5 .. 1.05
    assert (img[INSIDE] > 8).any(), "the term is visible on the test sphere"


def test_tf2_switches(renderer):
    # Specular off: the max() keeps only the rim part; ambient and up-rim off.
    params = {**TF2_PARAMS, "specular_term": False, "ambient_term": False, "up_rim_term": False}
    img = tf2_render(renderer, params)
    t = tf2_terms(np.nan_to_num(N), params)
    assert error(img, t["diffuse_warp"] + t["view"], INSIDE) <= SMOOTH_TOL  # measured 1.05


def test_tf2_commonly_quoted_constants_with_the_linear_warp(renderer):
    """α = β = 0.5, γ = 1 with w(x) = x: the diffuse term is k_d c (n·l + 1)/2 exactly."""
    params = {"k_d": "#ffffff", "warp_ramp": "linear", "debug": "diffuse_warp"}
    img = render(renderer, "tf2", params)
    expected = np.broadcast_to((np.nan_to_num(dot(N, LIGHT)) + 1) / 2, N.shape[:2])
    assert error(img, np.repeat(expected[..., None], 3, -1), INSIDE) <= SMOOTH_TOL  # 0.54


# -- Gooch -------------------------------------------------------------------------------------

GOOCH = {"k_d": "#b3a68c", "b": 0.55, "y": 0.3, "alpha": 0.25, "beta": 0.5}


def gooch_expected(n: np.ndarray, highlight: bool = False) -> np.ndarray:
    kd = np.array(rgb(GOOCH["k_d"]))
    k_cool = np.array([0, 0, GOOCH["b"]]) + GOOCH["alpha"] * kd
    k_warm = np.array([GOOCH["y"], GOOCH["y"], 0]) + GOOCH["beta"] * kd
    # The 256-texel gradient, linear: texel i holds the colour at t = i / 255.
    ti = (np.arange(256) / 255)[:, None]
    texels = as_texels(ti * k_warm + (1 - ti) * k_cool)
    t = (1 + np.nan_to_num(dot(n, LIGHT))) / 2
    color = sample_1d(texels, (t * 255 + 0.5) / 256, linear=True)
    if highlight:
        rv = np.maximum(dot(reflect_l(np.nan_to_num(n), LIGHT), V), 0.0)
        color = color + 0.8 * rv[..., None] ** 24
    return color


@pytest.mark.parametrize("lighting", ["per_fragment", "per_vertex"])
def test_gooch(renderer, lighting):
    img = render(renderer, "gooch", {**GOOCH, "lighting": lighting})
    # measured: 0.54 both ways (n·l is smooth: interpolating it per vertex costs little)
    assert error(img, gooch_expected(N), INSIDE) <= SMOOTH_TOL


def test_gooch_warm_faces_the_light(renderer):
    img = render(renderer, "gooch", GOOCH).astype(int)
    toward = np.unravel_index(
        np.argmax(np.where(INSIDE, dot(np.nan_to_num(N), LIGHT), -2)), INSIDE.shape
    )
    away = np.unravel_index(
        np.argmin(np.where(INSIDE, dot(np.nan_to_num(N), LIGHT), 2)), INSIDE.shape
    )
    warm, cool = img[toward], img[away]
    assert warm[0] > warm[2] and cool[2] > cool[0]  # yellow toward the light, blue away


def test_gooch_highlight(renderer):
    params = {**GOOCH, "lighting": "per_fragment", "highlight": True}
    params |= {"highlight_exponent": 24, "highlight_strength": 0.8}
    img = render(renderer, "gooch", params)
    assert error(img, gooch_expected(N, highlight=True), INSIDE) <= SMOOTH_TOL  # measured 0.99
