"""The edge (inking) techniques measured, not only compared with goldens: where the ink lies on
an orthographic unit sphere, how wide the strokes are, the Sobel passes against numpy on the
same G-buffer, and the silhouette-over-crease priority on a cube."""

from __future__ import annotations

import math
import subprocess
import sys
from typing import Any

import numpy as np
import pytest

from server.config import REPO_ROOT
from server.preset import Preset
from server.render.camera import look_at
from server.targets import available_targets

SIZE = 256
HEIGHT = 2.2  # the orthographic view's height in world units: the sphere's radius is 1
RADIUS = SIZE / HEIGHT  # the unit sphere's projected radius in pixels
WHITE = {"technique": "cel", "params": {"mode": "single", "lit_color": "#ffffff"}}


def sphere_with(edges: list[dict[str, Any]], samples: int = 4, size: int = SIZE) -> Preset:
    return Preset.model_validate(
        {
            "size": [size, size],
            "samples": samples,
            "scene": {
                "mesh": {"source": "builtin:sphere", "detail": 96},
                "camera": {"type": "orthographic", "eye": [0, 0, 5], "height": HEIGHT},
                "background": "#ffffff",
            },
            "material": WHITE,
            "edges": edges,
        }
    )


def ink_of(pixels: np.ndarray) -> np.ndarray:
    """Ink coverage per pixel: 0 on the white sphere and background, 1 on black ink."""
    return 1.0 - pixels.astype(np.float64).mean(axis=2) / 255.0


def polar(size: int) -> tuple[np.ndarray, np.ndarray]:
    y, x = np.mgrid[0:size, 0:size] + 0.5
    dx, dy = x - size / 2, y - size / 2
    return np.hypot(dx, dy), np.degrees(np.arctan2(dy, dx)) % 360.0


def check_ring(pixels: np.ndarray, lo: float, hi: float) -> None:
    ink = ink_of(pixels) > 0.5
    dist, angle = polar(pixels.shape[0])
    assert ink.sum() > 0, "no ink at all"
    inside = (dist[ink] >= lo) & (dist[ink] <= hi)
    assert inside.mean() >= 0.95, f"{inside.mean():.3f} of ink within [{lo:.1f}, {hi:.1f}] px"
    covered = np.unique(angle[ink].astype(int))
    assert len(covered) >= 0.95 * 360, f"ink covers {len(covered)} of 360 degrees"


def stroke_width(pixels: np.ndarray) -> float:
    """Mean width of a ring of ink: its area (antialiased coverage) over its mid circumference."""
    coverage = ink_of(pixels)
    dist, _ = polar(pixels.shape[0])
    ring = coverage * (dist > RADIUS * 0.5)
    area = float(ring.sum())
    mid = float((ring * dist).sum() / area)
    return area / (2 * math.pi * mid)


# (technique, params, inner limit, outer limit): methods that grow geometry put ink outside the
# silhouette, the per-pixel ones inside it.
W = 3.0
SURFACE_BAND = RADIUS * (1 - math.sqrt(1 - 0.25**2))  # where |n·v| < 0.25 on the sphere
RINGS = [
    ("surface_angle", {"threshold": 0.25}, RADIUS - SURFACE_BAND - 1, RADIUS + 1),
    # Back faces moved toward the eye show where the body is thinner than the bias: inside.
    ("backface", {"bias": "slope", "factor": 16.0, "units": 16.0}, RADIUS - 4, RADIUS + 1),
    ("backface", {"bias": "constant", "delta": 0.3}, RADIUS - 4, RADIUS + 1),
    ("edge_expansion", {"width": W}, RADIUS - 1, RADIUS + W + 1),
    ("shell", {"width": W}, RADIUS - 1, RADIUS + W + 1),
    ("sobel", {}, RADIUS - 3, RADIUS + 2),
    ("explicit_edges", {"silhouette_width": W}, RADIUS - 1, RADIUS + W + 1),
]


@pytest.mark.parametrize(("technique", "params", "lo", "hi"), RINGS)
def test_ink_lies_on_the_silhouette(renderer, technique, params, lo, hi) -> None:
    frame = renderer.render(sphere_with([{"technique": technique, "params": params}]))
    check_ring(frame.pixels, lo, hi)


@pytest.mark.parametrize("technique", ["edge_expansion", "shell", "explicit_edges"])
@pytest.mark.parametrize("width", [1.0, 3.0, 6.0])
def test_stroke_width_is_honoured(renderer, technique, width) -> None:
    key = "silhouette_width" if technique == "explicit_edges" else "width"
    frame = renderer.render(sphere_with([{"technique": technique, "params": {key: width}}]))
    measured = stroke_width(frame.pixels)
    assert abs(measured - width) <= 1.0, f"{technique}: {measured:.2f} px for {width} px"


def test_stroke_width_does_not_depend_on_output_size(renderer) -> None:
    edges = [{"technique": "shell", "params": {"width": 4.0}}]
    small = stroke_width(renderer.render(sphere_with(edges, size=128)).pixels)
    large = stroke_width(renderer.render(sphere_with(edges, size=512)).pixels)
    assert abs(small - 4.0) <= 1.0 and abs(large - 4.0) <= 1.0, (small, large)


def numpy_sobel(gbuffer: np.ndarray, near: float, far: float) -> tuple[np.ndarray, np.ndarray]:
    """The 3x3 Sobel magnitudes of the encoded normal (RGB) and of the depth (A, in view units),
    borders clamped: computed independently of the shaders' separable form."""
    g = np.pad(gbuffer.astype(np.float64), ((1, 1), (1, 1), (0, 0)), mode="edge")
    kx = np.array([[-1, 0, 1], [-2, 0, 2], [-1, 0, 1]], dtype=np.float64)
    h, w = gbuffer.shape[:2]
    gx = np.zeros((h, w, 4))
    gy = np.zeros((h, w, 4))
    for i in range(3):
        for j in range(3):
            window = g[i : i + h, j : j + w]
            gx += kx[i, j] * window
            gy += kx.T[i, j] * window
    normal = np.sqrt((gx[..., :3] ** 2).sum(-1) + (gy[..., :3] ** 2).sum(-1))
    depth = np.hypot(gx[..., 3], gy[..., 3]) * (far - near)
    return normal, depth


def test_sobel_passes_match_numpy_on_the_same_gbuffer(renderer) -> None:
    preset = Preset.model_validate(
        {
            "size": [128, 96],
            "scene": {
                "mesh": "builtin:part",
                "camera": {"type": "perspective", "eye": [1.6, 1.4, 2.4]},
            },
            "edges": [{"technique": "sobel"}],
        }
    )
    renderer.render(preset, "sobel.edges", keep=("normal",))
    gbuffer = renderer.read_float(renderer.last_targets["gbuffer"])
    edges = renderer.read_float(renderer.last_targets["sobel.edges"])
    near, far = preset.scene.camera.near, preset.scene.camera.far
    normal, depth = numpy_sobel(gbuffer, near, far)
    assert normal.max() > 1.0 and depth.max() > 1.0  # the scene has both kinds of edge
    assert np.abs(edges[..., 0] - normal).max() <= 1 / 255
    assert np.abs(edges[..., 1] - depth).max() <= 1 / 255
    params = preset.edges[0].params
    mask = (normal > params.normal_threshold) | (depth > params.depth_threshold)
    decided = (np.abs(normal - params.normal_threshold) > 1e-3) & (
        np.abs(depth - params.depth_threshold) > 1e-3
    )
    assert np.array_equal((edges[..., 2] > 0.5)[decided], mask[decided])


def test_sobel_composite_inks_exactly_where_the_edges_target_says(renderer) -> None:
    """The composite computes the mask itself (one pass, edges/sobel.glsl); the inspector's
    sobel.edges target computes it too: the final image must be the image inked exactly where
    that target's mask is set, on a mesh with creases and silhouettes, MSAA on and off."""
    for samples in (1, 4):
        preset = Preset.model_validate(
            {
                "size": [160, 120],
                "samples": samples,
                "scene": {
                    "mesh": "builtin:part",
                    "camera": {"type": "perspective", "eye": [1.6, 1.4, 2.4]},
                },
                "edges": [{"technique": "sobel", "params": {"color": "#ff0000"}}],
            }
        )
        final = renderer.render(preset, "final", keep=("sobel.edges", "color")).pixels
        mask = renderer.read_float(renderer.last_targets["sobel.edges"])[..., 2] > 0.5
        image = renderer.render(preset, "color").pixels
        assert 200 < mask.sum() < mask.size // 4  # edges, not everything
        expected = image.copy()
        expected[mask] = (255, 0, 0)
        assert np.array_equal(final, expected), (samples, int((final != expected).any(-1).sum()))


def test_sobel_switched_off_leaves_the_image(renderer) -> None:
    off = sphere_with([{"technique": "sobel", "params": {"enabled": False}}])
    none = sphere_with([])
    assert np.array_equal(renderer.render(off).pixels, renderer.render(none).pixels)


def cube_corner_view(edges_params: dict[str, Any]) -> Preset:
    grey = {"technique": "cel", "params": {"mode": "single", "lit_color": "#808080"}}
    return Preset.model_validate(
        {
            "size": [SIZE, SIZE],
            "samples": 1,
            "scene": {
                "mesh": {"source": "builtin:cube", "normals": "flat"},
                "camera": {"type": "orthographic", "eye": [3, 3, 3], "height": HEIGHT},
                "background": "#808080",
            },
            "material": grey,
            "edges": [{"technique": "explicit_edges", "params": edges_params}],
        }
    )


def test_an_edge_that_is_crease_and_silhouette_is_drawn_as_silhouette(renderer) -> None:
    """Seen along a diagonal, the cube's outline is a hexagon of edges that are creases and
    silhouettes at once; the three edges meeting at the near corner are creases only."""
    params = {
        "crease_color": "#ffffff",
        "silhouette_color": "#000000",
        "crease_width": 2.0,
        "silhouette_width": 2.0,
    }
    pixels = renderer.render(cube_corner_view(params)).pixels.astype(int)
    grey = pixels.mean(axis=2)
    white, black = grey > 200, grey < 50
    assert white.sum() > 100 and black.sum() > 100
    view = look_at(np.array([3.0, 3.0, 3.0]), np.zeros(3), np.array([0.0, 1.0, 0.0]))

    def project(corner: tuple[int, int, int]) -> np.ndarray:
        v = view @ np.array([*(np.array(corner) / math.sqrt(3)), 1.0])
        return np.array(
            [(v[0] / (HEIGHT / 2) + 1) * SIZE / 2, (1 - v[1] / (HEIGHT / 2)) * SIZE / 2]
        )

    near = project((1, 1, 1))
    creases = [project(c) for c in ((-1, 1, 1), (1, -1, 1), (1, 1, -1))]
    y, x = np.mgrid[0:SIZE, 0:SIZE] + 0.5
    points = np.stack([x, y], -1)

    def distance_to_segment(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        t = np.clip(((points - a) @ (b - a)) / ((b - a) @ (b - a)), 0.0, 1.0)
        return np.linalg.norm(points - (a + t[..., None] * (b - a)), axis=-1)

    to_crease = np.min([distance_to_segment(near, c) for c in creases], axis=0)
    # White only along the three inner creases, and not at their outer ends, where the outline
    # (crease and silhouette at once) takes over in black.
    # (A hidden crease may leave its last pixel where it meets the outline at a corner.)
    assert (to_crease[white] <= 2.5).mean() >= 0.99, "crease colour away from the inner creases"
    # The outline: the six corners other than the near and the far one, in turn around.
    ring = [project(c) for c in ((1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, 1, 1), (-1, -1, 1))]
    ring = [*ring, project((1, -1, 1))]
    for a, b in zip(ring, ring[1:] + ring[:1], strict=True):
        mid = np.linalg.norm(points - (a + b) / 2, axis=-1) <= 4
        assert not white[mid].any(), "crease colour on the outline"
        assert black[mid].sum() >= 3, "an outline edge without silhouette ink"
    dist, angle = polar(SIZE)
    hexagon = float(np.linalg.norm(creases[0] - near))  # corners' projected radius
    assert (dist[black] >= hexagon * math.cos(math.pi / 6) - 1).mean() >= 0.99
    covered = np.unique(angle[black].astype(int))
    assert len(covered) >= 0.95 * 360, "the outline is not all silhouette-coloured"


def test_edge_type_view_colours_each_class(renderer) -> None:
    preset = Preset.model_validate(
        {
            "size": [192, 192],
            "scene": {
                "mesh": "builtin:part",
                "camera": {"type": "perspective", "eye": [1.6, 1.4, 2.4]},
            },
            "edges": [{"technique": "explicit_edges", "params": {"show_classes": True}}],
        }
    )
    pixels = renderer.render(preset, "edge_lines").pixels.astype(int)
    wanted = {"silhouette": (232, 32, 42), "crease": (31, 99, 232)}
    for name, colour in wanted.items():
        near = np.abs(pixels - np.array(colour)).max(axis=2) <= 12
        assert near.sum() >= 20, f"no {name} colour in the edge-type view"


def test_layer_target_is_shown_over_white(renderer) -> None:
    pixels = renderer.render(sphere_with([{"technique": "shell"}]), "shell").pixels
    corner = pixels[:8, :8].reshape(-1, 3)
    assert (corner == 255).all()  # no ink, no scene: white


def test_repeated_technique_gets_its_own_targets(renderer) -> None:
    edges = [{"technique": "sobel"}, {"technique": "sobel", "params": {"use_depth": False}}]
    preset = sphere_with(edges, size=64)
    names = available_targets(preset)
    assert {"sobel", "sobel.edges", "sobel-2", "sobel.edges-2"} <= set(names)
    first = renderer.render(preset, "sobel.edges").pixels
    second = renderer.render(preset, "sobel.edges-2").pixels
    assert not np.array_equal(first, second)


def test_every_preset_plans_exactly_the_targets_it_declares(renderer) -> None:
    from server.pipeline import build_graph
    from server.render.plan import SceneInfo

    for path in sorted((REPO_ROOT / "presets").glob("*.json")):
        preset = Preset.model_validate_json(path.read_text())
        names = available_targets(preset)
        # Every target asked for: nothing fused away, each has its node (the G-buffer the scene
        # node's attached target where the single-sampled scene pass writes it).
        graph = build_graph(preset, SceneInfo(1, preset.width, preset.height), names)
        assert graph.names() == names, path.name
        made = {t for n in graph.nodes for t in n.makes()}
        assert all(graph.node_of(name) in made for name in graph.names()), path.name


def test_render_core_never_imports_the_techniques() -> None:
    code = (
        "import sys, server.render.renderer, server.render.passes;"
        "bad = [m for m in sys.modules if m.startswith(('server.techniques', 'server.preset',"
        " 'fastapi'))];"
        "print(bad); sys.exit(1 if bad else 0)"
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=REPO_ROOT, capture_output=True)
    assert done.returncode == 0, done.stdout.decode() + done.stderr.decode()
