"""Per-view culling of ink draws (server/render/meshes/view_cull.py): the surface angle, edge
expansion and the shell draw only the triangles the view needs, and their images stay those of
drawing everything."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import server.render.passes.mesh_draw as mesh_draw
from server.preset import Preset
from tests import ink_geometry as ig

CULLED = mesh_draw.view_subset  # as the module defines it, before any test replaces it
WHITE = {"technique": "cel", "params": {"mode": "single", "lit_color": "#ffffff"}}
VIEWS = {
    "teapot": ("builtin:teapot", {"type": "perspective", "eye": [0, 0.9, 3.6], "fov": 38}),
    "torus": (
        {"source": "builtin:torus", "detail": 48},
        {"type": "perspective", "eye": [0, 2.2, 3]},
    ),
    "sphere": (
        {"source": "builtin:sphere", "detail": 48},
        {"type": "orthographic", "eye": [1, 2, 4]},
    ),
    "part": ("builtin:part", {"type": "perspective", "eye": [1.6, 1.4, 2.4]}),
}
METHODS = {
    "surface_angle": {"threshold": 0.3},
    "edge_expansion": {"width": 3.0},
    "shell": {"width": 3.0},
}


def scene(name: str, technique: str, samples: int = 4) -> Preset:
    mesh, camera = VIEWS[name]
    return Preset.model_validate(
        {
            "size": [256, 256],
            "samples": samples,
            "scene": {"mesh": mesh, "camera": camera, "background": "#ffffff"},
            "material": WHITE,
            "edges": [{"technique": technique, "params": METHODS[technique]}],
        }
    )


def both_ways(renderer, monkeypatch, preset: Preset) -> tuple[np.ndarray, np.ndarray, Any]:
    """The frame culled, the frame with every triangle, and the (kept, all) index counts."""
    counts: list[tuple[int, int]] = []

    def counting(frame, draw, buffer):  # noqa: ANN001, ANN202
        sub = CULLED(frame, draw, buffer)
        counts.append((sub.index_count, buffer.index_count))
        return sub

    monkeypatch.setattr(mesh_draw, "view_subset", counting)
    culled = renderer.render(preset).pixels.astype(int)
    monkeypatch.setattr(mesh_draw, "view_subset", lambda frame, draw, buffer: buffer)
    full = renderer.render(preset).pixels.astype(int)
    return culled, full, counts[-1]


@pytest.mark.parametrize("name", list(VIEWS))
def test_surface_angle_draws_only_grazing_faces_and_the_same_image(
    renderer, monkeypatch, name
) -> None:
    culled, full, (kept, total) = both_ways(renderer, monkeypatch, scene(name, "surface_angle"))
    assert kept < total
    differ = (np.abs(culled - full).max(axis=2) > 8).mean()
    # A handful of pixels: MSAA shades at the pixel centre, which may lie past a triangle.
    assert differ <= 0.0005, f"{differ:.3%} of pixels differ"


@pytest.mark.parametrize("name", list(VIEWS))
@pytest.mark.parametrize("technique", ["edge_expansion", "shell"])
def test_moved_geometry_draws_only_the_silhouette_band(
    renderer, monkeypatch, technique, name
) -> None:
    """The same ink, drawn around the silhouette edges only: the band beyond two rings of
    faces is drawn by a strip along each silhouette edge instead of the rings of offset faces
    behind the contour, at the silhouette's own depth, so a little more ink may show in narrow
    gaps (the teapot's lid)."""
    culled, full, _ = both_ways(renderer, monkeypatch, scene(name, technique, 1))
    ink_culled, ink_full = ig.ink_mask(culled), ig.ink_mask(full)
    assert ink_full.sum() > 500
    lost = (ink_full & ~ink_culled).sum() / ink_full.sum()
    gained = (ink_culled & ~ink_full).sum() / ink_full.sum()
    assert lost <= 0.01, f"{lost:.2%} of the ink lost"
    assert gained <= 0.1, f"{gained:.2%} more ink"


def test_the_reference_teapot_draws_a_fraction(renderer, monkeypatch) -> None:
    """The benchmark's scene (bench/reference.py): what each method still draws."""
    from bench.reference import reference_preset

    shares = {}
    for technique in METHODS:
        data = reference_preset()
        data["edges"] = [{"technique": technique}]
        _, _, (kept, total) = both_ways(renderer, monkeypatch, Preset.model_validate(data))
        shares[technique] = kept / total
    assert shares["surface_angle"] <= 0.45, shares
    assert shares["edge_expansion"] <= 0.2 and shares["shell"] <= 0.3, shares
