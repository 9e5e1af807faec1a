"""Every edge method measured on meshes that are neither spheres nor cubes: a torus seen along
its axis and at a slant (saddle-shaped, concave all round its hole), the teapot from the side and
from above (handle, spout, lid), flat-shaded icosahedron and octahedron, and the machined part.
Where the ink lies is checked against the silhouette and crease edges found in numpy from the
mesh and the camera (tests/ink_geometry.py), never against what an ink shader computes; how wide
it is, by its run across the edge at every visible point of it.

Views left out of a method's test are left out for what the method is documented to do there,
not for failing: back-face biasing inks the inside of the teapot seen through its open spout and
lid (those are back faces) and pushes back faces through the part's thin bore wall; Sobel's depth
test inks faces seen at a grazing angle (the icosahedron's, the part's plate corners) and the
teapot's thin handle whole, since their depth changes faster than its threshold per pixel.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from server.config import REPO_ROOT
from server.pipeline import build_graph
from server.preset import Preset
from server.render.renderer import Renderer
from tests import ink_geometry as ig

SIZE = 256
W = 3.0  # the width asked of the methods that take one
WHITE = {"technique": "cel", "params": {"mode": "single", "lit_color": "#ffffff"}}
ICOSAHEDRON = {"source": "file:icosahedron.obj", "normals": "flat"}
OCTAHEDRON = {"source": "file:octahedron.obj", "normals": "flat"}
TORUS = {"source": "builtin:torus", "detail": 64}
VIEWS: dict[str, tuple[Any, dict[str, Any]]] = {
    # The view along the axis, orthographic; the hole's rim is a silhouette too.
    "torus-axis": (TORUS, {"type": "orthographic", "eye": [0, 4, 0], "up": [0, 0, -1]}),
    "torus-tilt": (TORUS, {"type": "perspective", "eye": [0, 2.2, 3]}),
    "teapot-side": ("builtin:teapot", {"type": "perspective", "eye": [0, 0.9, 3.6], "fov": 38}),
    "teapot-top": ("builtin:teapot", {"type": "orthographic", "eye": [0.3, 4, 1.0]}),
    "icosahedron": (ICOSAHEDRON, {"type": "perspective", "eye": [1.2, 1.9, 2.9]}),
    "octahedron": (OCTAHEDRON, {"type": "perspective", "eye": [1.5, 1.2, 3.1]}),
    "part": ("builtin:part", {"type": "perspective", "eye": [1.6, 1.4, 2.4]}),
}
GROWN = ["edge_expansion", "shell", "explicit_edges"]  # methods that take a width in pixels
# A few stray pixels (a hidden edge's end poking out at a corner) are not a band: at most this
# share of the ink may lie off it. The defect this guards against put 2-20 % there.
STRAY = 0.002


def scene(mesh: Any, camera: dict[str, Any], edges: list[dict[str, Any]]) -> Preset:
    return Preset.model_validate(
        {
            "size": [SIZE, SIZE],
            "samples": 1,
            "scene": {"mesh": mesh, "camera": camera, "background": "#ffffff"},
            "material": WHITE,
            "edges": edges,
        }
    )


@pytest.fixture(scope="module")
def ink_renderer(gl_ctx, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Renderer]:
    tmp = tmp_path_factory.mktemp("ink-meshes")
    meshes = tmp / "meshes"
    meshes.mkdir()
    for name in ("icosahedron", "octahedron"):
        (meshes / f"{name}.obj").write_bytes(ig.polyhedron_obj(name))
    r = Renderer(gl_ctx, REPO_ROOT / "shaders", meshes, tmp / "uploads", planner=build_graph)
    yield r
    assert gl_ctx.error == "GL_NO_ERROR"
    r.cache.release()


@pytest.fixture(scope="module")
def views(ink_renderer: Renderer) -> dict[str, ig.View]:
    """Each view's geometry, computed once per module, on first use."""

    class Lazy(dict):
        def __missing__(self, name: str) -> ig.View:
            mesh, camera = VIEWS[name]
            view = self[name] = ig.view_of(ink_renderer, scene(mesh, camera, []))
            return view

    return Lazy()


def ink_of(renderer: Renderer, name: str, technique: str, params: dict[str, Any]) -> np.ndarray:
    mesh, camera = VIEWS[name]
    pixels = renderer.render(scene(mesh, camera, [{"technique": technique, "params": params}]))
    return ig.ink_mask(pixels.pixels)


def grown_params(technique: str, width: float) -> dict[str, Any]:
    return {"silhouette_width": width} if technique == "explicit_edges" else {"width": width}


def band_points(view: ig.View, technique: str) -> ig.EdgePoints:
    """Where a method may ink: the visible silhouette, and for the methods that draw them, the
    visible border, crease and material edges too."""
    silhouette, _, classed = ig.edge_kinds(view)
    drawn = silhouette | classed if technique in ("explicit_edges", "sobel") else silhouette
    return ig.edge_points(view, drawn)


def off_band(ink: np.ndarray, band: ig.EdgePoints, limit: float) -> float:
    return ig.far_from(ink, band.xy, limit) / max(int(ink.sum()), 1)


@pytest.mark.parametrize("name", list(VIEWS))
@pytest.mark.parametrize("technique", GROWN)
def test_grown_ink_lies_on_the_silhouette(ink_renderer, views, technique, name) -> None:
    """Within the width (and a pixel) of a visible silhouette: none on the surface away from
    every silhouette, where edge expansion's folded faces used to fight the surface."""
    view = views[name]
    ink = ink_of(ink_renderer, name, technique, grown_params(technique, W))
    share = off_band(ink, band_points(view, technique), W + 1.5)
    assert share <= STRAY, f"{technique} on {name}: {share:.2%} of the ink off its band"


def outline_points(view: ig.View, reach: float) -> ig.EdgePoints:
    """Visible silhouette points with only background beyond them out to ``reach`` px and no
    visible crease, border or material edge within ``reach`` px: where one stroke can be
    measured on its own."""
    silhouette, _, classed = ig.edge_kinds(view)
    points = ig.edge_points(view, silhouette)
    others = ig.edge_points(view, classed & ~silhouette)
    near = ig.distance_to(points.xy, others.xy) < reach
    keep = ig.clear_outside(view, points, reach) & ~near
    return ig.EdgePoints(
        points.xy[keep], points.edge[keep], points.across[keep], points.along[keep]
    )


@pytest.mark.parametrize("name", list(VIEWS))
@pytest.mark.parametrize("technique", GROWN)
def test_grown_stroke_width_holds(ink_renderer, views, technique, name) -> None:
    points = outline_points(views[name], 2 * W + 4)
    assert len(points) >= 200, f"only {len(points)} outline points to measure on {name}"
    ink = ink_of(ink_renderer, name, technique, grown_params(technique, W))
    widths = ig.run_widths(ink, points, 2 * W + 4)
    assert np.isnan(widths).mean() <= 0.05, f"{np.isnan(widths).mean():.1%} of the outline bare"
    widths = widths[np.isfinite(widths)]
    median, close = float(np.median(widths)), float((np.abs(widths - W) <= 1.5).mean())
    assert abs(median - W) <= 1.0, f"{technique} on {name}: median {median:.2f} px for {W}"
    assert close >= 0.9, f"{technique} on {name}: {close:.0%} of the outline within 1.5 px of {W}"


# Orthographic views of the flat icosahedron in which some visible creases lie beside a face
# that rises toward the eye (the crease quad's half over that face must not be lost to the
# depth test).
CREASE_VIEWS = [[-2.05, -0.04, -2.83], [2.39, -0.89, -2.4], [0.77, 3.3, 0.87]]


@pytest.mark.parametrize("eye", CREASE_VIEWS, ids=lambda e: "eye" + "_".join(map(str, e)))
@pytest.mark.parametrize("width", [3.0, 6.0])
def test_every_visible_crease_keeps_its_width(ink_renderer, eye, width) -> None:
    camera = {"type": "orthographic", "eye": eye}
    view = ig.view_of(ink_renderer, scene(ICOSAHEDRON, camera, []))
    # 30°: the icosahedron's edges (41.8° between face normals) are creases.
    params = {"crease_angle": 30.0, "crease_width": width}
    silhouette, crease, classed = ig.edge_kinds(view, 30.0)
    points = ig.edge_points(view, crease, 30.0)
    others = ig.edge_points(view, silhouette | classed, 30.0)
    index, every = np.flatnonzero(crease), np.flatnonzero(silhouette | classed)
    mine = ig.EdgePoints(points.xy, index[points.edge], points.across, points.along)
    theirs = ig.EdgePoints(others.xy, every[others.edge], others.across, others.along)
    # The middle of each crease, away from the other edges meeting at its ends.
    keep = (mine.along > 0.2) & (mine.along < 0.8) & ig.alone(mine, theirs, width + 2)
    middle = ig.EdgePoints(mine.xy[keep], mine.edge[keep], mine.across[keep], mine.along[keep])
    pixels = ink_renderer.render(
        scene(ICOSAHEDRON, camera, [{"technique": "explicit_edges", "params": params}])
    ).pixels
    widths = ig.run_widths(ig.ink_mask(pixels), middle, width + 4)
    measured = {}
    for edge in np.unique(middle.edge):
        here = widths[middle.edge == edge]
        if len(here) >= 6:
            measured[int(edge)] = float(np.nanmedian(here))
    assert len(measured) >= 6, f"only {len(measured)} creases to measure"
    bad = {e: round(w, 2) for e, w in measured.items() if abs(w - width) > 1.0}
    assert not bad, f"creases off {width} px: {bad} (of {len(measured)})"


def view_vectors(view: ig.View) -> np.ndarray:
    """(H, W, 3) unit vectors from the surface toward the eye in view space, per pixel."""
    if view.cam.orthographic:
        return np.broadcast_to(np.array([0.0, 0.0, 1.0]), (view.height, view.width, 3))
    y, x = np.mgrid[0 : view.height, 0 : view.width] + 0.5
    ndc_x, ndc_y = 2 * x / view.width - 1, 1 - 2 * y / view.height
    ray = np.stack([ndc_x / view.cam.proj[0, 0], ndc_y / view.cam.proj[1, 1], -np.ones_like(x)])
    ray = np.moveaxis(ray, 0, -1)
    return -ray / np.linalg.norm(ray, axis=-1, keepdims=True)


@pytest.mark.parametrize("name", list(VIEWS))
def test_surface_angle_inks_where_the_surface_turns_away(ink_renderer, views, name) -> None:
    """Its band is where |n·v| < threshold on the surface: from the G-buffer's normals and the
    camera's rays in numpy. (On a flat face seen edge-on that is the whole face: its
    documented failure, which the band includes.)"""
    view, threshold = views[name], 0.25
    ink = ink_of(ink_renderer, name, "surface_angle", {"threshold": threshold})
    ndotv = np.abs((view.normal * view_vectors(view)).sum(-1))
    surface = np.isfinite(view.depth)
    expected = surface & (ndotv < threshold)
    decided = surface & (np.abs(ndotv - threshold) > 0.01)
    wrong = int((ink != expected)[decided].sum()) + int((ink & ~surface).sum())
    assert wrong <= STRAY * expected.sum(), f"{wrong} pixels off the |n·v| band on {name}"


@pytest.mark.parametrize("name", ["torus-axis", "icosahedron", "octahedron"])
@pytest.mark.parametrize("bias", ["slope", "constant"])
def test_backface_ink_hugs_the_silhouette(ink_renderer, views, name, bias) -> None:
    """Back faces moved toward the eye show within a few pixels of the silhouette (inside it:
    where the body is thinner than the bias); no width is promised (see backface.py)."""
    view = views[name]
    ink = ink_of(ink_renderer, name, "backface", {"bias": bias})
    assert ink.sum() > 0
    share = off_band(ink, band_points(view, "backface"), 4.5)
    assert share <= STRAY, f"backface ({bias}) on {name}: {share:.2%} of the ink off its band"


@pytest.mark.parametrize("name", ["torus-axis", "octahedron"])
def test_sobel_ink_hugs_the_edges(ink_renderer, views, name) -> None:
    """The 3x3 filter marks a pixel either side of a discontinuity: about 2 px wide, on it."""
    view = views[name]
    ink = ink_of(ink_renderer, name, "sobel", {})
    share = off_band(ink, band_points(view, "sobel"), 2.5)
    assert share <= STRAY, f"sobel on {name}: {share:.2%} of the ink off its band"
    widths = ig.run_widths(ink, outline_points(view, 10.0), 10.0)
    median = float(np.nanmedian(widths))
    assert abs(median - 2.0) <= 1.0, f"sobel on {name}: median {median:.2f} px"
