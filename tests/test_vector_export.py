"""The vector export (SVG, PDF of the visible edges) against answers known exactly: a cube and
an octahedron seen along a body diagonal, a torus along its axis, one plate partly behind
another; the written files parsed back (XML, a PDF library); and every explicit-edges preset's
SVG, rasterised by resvg, against the GPU's own explicit-edges layer."""

from __future__ import annotations

import io
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pypdf
import pytest
import resvg_py
from PIL import Image
from pypdf.generic import ContentStream

from server.preset import Preset
from server.render.vector import VectorLimitError, write_pdf, write_svg
from server.worker.vector_job import make_drawing

PRESETS = Path(__file__).resolve().parent.parent / "presets"
SVG = "{http://www.w3.org/2000/svg}"
SIZE = 256
HEIGHT = 2.4  # orthographic view height in world units
PX = SIZE / HEIGHT  # pixels per world unit
S = 1.0 / math.sqrt(3.0)  # the built-in cube's half size

OCTAHEDRON = """
v 1 0 0
v -1 0 0
v 0 1 0
v 0 -1 0
v 0 0 1
v 0 0 -1
f 1 3 5
f 3 2 5
f 2 4 5
f 4 1 5
f 3 1 6
f 2 3 6
f 4 2 6
f 1 4 6
"""

# A square at z = -1 and a strip in front of it at z = +1 covering its left edge's middle.
PLATES = """
v -1 -1 -1
v 1 -1 -1
v 1 1 -1
v -1 1 -1
v -2 -0.5 1
v 0 -0.5 1
v 0 0.5 1
v -2 0.5 1
f 1 2 3
f 1 3 4
f 5 6 7
f 5 7 8
"""


def ortho(source: str, eye: list[float], up: list[float], **edge_params: Any) -> Preset:
    return Preset.model_validate(
        {
            "name": "vector-test",
            "size": [SIZE, SIZE],
            "samples": 1,
            "scene": {
                "mesh": {"source": source, "normals": "flat"},
                "camera": {
                    "type": "orthographic",
                    "eye": eye,
                    "target": [0, 0, 0],
                    "up": up,
                    "height": HEIGHT,
                },
                "background": "#ffffff",
            },
            "material": {"technique": "cel"},
            "edges": [{"technique": "explicit_edges", "params": edge_params}],
        }
    )


def project(points: np.ndarray, eye: list[float], up: list[float]) -> np.ndarray:
    """Orthographic projection to output pixels (y down), from the camera's own basis."""
    f = -np.asarray(eye, float) / np.linalg.norm(eye)
    right = np.cross(f, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, f)
    p = np.atleast_2d(points)
    return np.column_stack([SIZE / 2 + p @ right * PX, SIZE / 2 - p @ true_up * PX])


def parse_svg(data: bytes) -> dict[str, list[tuple[np.ndarray, bool]]]:
    """Group id -> its paths as (points, closed), parsed from the file's path data."""
    root = ET.fromstring(data)
    assert root.tag == f"{SVG}svg"
    assert root.get("viewBox") == f"0 0 {SIZE} {SIZE}"
    groups = {}
    for g in root.iter(f"{SVG}g"):
        paths = []
        for path in g.iter(f"{SVG}path"):
            d = path.get("d", "")
            assert re.fullmatch(r"M[-\d.]+ [-\d.]+(L[-\d.]+ [-\d.]+)+Z?", d), d
            numbers = [float(v) for v in re.findall(r"-?[\d.]+", d)]
            paths.append((np.array(numbers).reshape(-1, 2), d.endswith("Z")))
        groups[g.get("id")] = paths
    return groups


def segments(paths: list[tuple[np.ndarray, bool]]) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for points, closed in paths:
        ring = np.vstack([points, points[:1]]) if closed else points
        out.extend(zip(ring[:-1], ring[1:], strict=True))
    return out


def same_segments(found: list, expected: list, tol: float = 0.02) -> bool:
    """The two lists hold the same segments, in any order and direction."""
    left = list(expected)
    for a, b in found:
        match = next(
            (
                i
                for i, (p, q) in enumerate(left)
                if (np.abs(a - p).max() < tol and np.abs(b - q).max() < tol)
                or (np.abs(a - q).max() < tol and np.abs(b - p).max() < tol)
            ),
            None,
        )
        if match is None:
            return False
        left.pop(match)
    return not left


def mitred(polygon: np.ndarray, distance: float) -> np.ndarray:
    """A convex polygon's corners moved out so each side lies ``distance`` further out (where
    the two neighbouring sides' offset lines meet)."""
    centre = polygon.mean(axis=0)
    out = []
    for i, p in enumerate(polygon):
        lines = []
        for q in (polygon[i - 1], polygon[(i + 1) % len(polygon)]):
            n = np.array([q[1] - p[1], p[0] - q[0]]) / np.linalg.norm(q - p)
            n = n if n @ (p - centre) > 0 else -n
            lines.append((n, n @ p + distance))
        (n1, c1), (n2, c2) = lines
        out.append(np.linalg.solve(np.array([n1, n2]), np.array([c1, c2])))
    return np.array(out)


def hull_order(points: np.ndarray) -> np.ndarray:
    centre = points.mean(axis=0)
    return points[np.argsort(np.arctan2(*(points - centre).T[::-1]))]


def export(renderer, preset: Preset, **kw: Any) -> dict[str, list[tuple[np.ndarray, bool]]]:
    return parse_svg(write_svg(make_drawing(renderer, preset, **kw)))


# -- a cube along its body diagonal: the hexagon and the Y ------------------------------------

CUBE_EYE, UP = [3.0, 3.0, 3.0], [0.0, 1.0, 0.0]
CORNERS = np.array([[x, y, z] for x in (S, -S) for y in (S, -S) for z in (S, -S)])
RIM = CORNERS[np.abs(CORNERS.sum(axis=1)) < 1.5 * S]  # the six corners on the outline
CENTRE = np.array([SIZE / 2, SIZE / 2])


def test_cube_outline_is_one_closed_hexagon_outside_the_edges(renderer) -> None:
    groups = export(renderer, ortho("builtin:cube", CUBE_EYE, UP))
    [(points, closed)] = groups["silhouette"]
    assert closed and len(points) == 6
    # Drawn outward by half its 3 px width, as the GPU widens it: the hexagon mitred out.
    expected = mitred(hull_order(project(RIM, CUBE_EYE, UP)), 1.5)
    assert same_segments(segments([(hull_order(points), True)]), segments([(expected, True)]))


def test_cube_outline_in_perspective(renderer) -> None:
    eye, fov = [1.6, 1.6, 1.6], 50.0
    preset = ortho("builtin:cube", eye, UP)
    preset.scene.camera = Preset.model_validate(
        {"scene": {"camera": {"type": "perspective", "eye": eye, "fov": fov}}}
    ).scene.camera
    [(points, closed)] = export(renderer, preset)["silhouette"]
    assert closed and len(points) == 6
    # A pinhole from the camera's own basis: the near rim corners spread wider than the far.
    f = -np.asarray(eye) / np.linalg.norm(eye)
    right = np.cross(f, UP) / np.linalg.norm(np.cross(f, UP))
    up = np.cross(right, f)
    rel = RIM - eye
    scale = SIZE / 2 / math.tan(math.radians(fov) / 2) / (rel @ f)
    rim = np.column_stack([SIZE / 2 + rel @ right * scale, SIZE / 2 - rel @ up * scale])
    expected = mitred(hull_order(rim), 1.5)
    assert same_segments(segments([(hull_order(points), True)]), segments([(expected, True)]))


def test_cube_shows_its_three_near_creases_and_hides_the_far_three(renderer) -> None:
    near = [c for c in RIM if c.sum() > 0]  # ends of the creases from the corner (S, S, S)
    far = [c for c in RIM if c.sum() < 0]
    expected = [(CENTRE, project(c, CUBE_EYE, UP)[0]) for c in near]
    plain = export(renderer, ortho("builtin:cube", CUBE_EYE, UP))
    assert same_segments(segments(plain["crease"]), expected)
    assert "hidden-crease" not in plain

    drafted = export(renderer, ortho("builtin:cube", CUBE_EYE, UP), hidden=True)
    assert same_segments(segments(drafted["crease"]), expected)  # no stub of a hidden one
    hidden = segments(drafted["hidden-crease"])
    assert len(hidden) == 3
    for corner in far:  # from the far corner (behind the centre) to within 1.5 px of the rim
        tip = project(corner, CUBE_EYE, UP)[0]
        ends = [b if np.abs(a - CENTRE).max() < 0.02 else a for a, b in hidden]
        assert min(np.linalg.norm(e - tip) for e in ends) < 1.5
    assert drafted["hidden-silhouette"] == []


# -- an octahedron along (1, 1, 1): hexagon, the near triangle, the far one hidden ------------


def test_octahedron_outline_and_near_face(renderer) -> None:
    (Path(renderer.meshes_dir)).mkdir(parents=True, exist_ok=True)
    (Path(renderer.meshes_dir) / "octahedron.obj").write_text(OCTAHEDRON)
    preset = ortho("file:octahedron.obj", CUBE_EYE, UP)
    groups = export(renderer, preset, hidden=True)
    vertices = np.vstack([np.eye(3), -np.eye(3)])
    [(outline, closed)] = groups["silhouette"]
    assert closed and len(outline) == 6
    expected = mitred(hull_order(project(vertices, CUBE_EYE, UP)), 1.5)
    assert same_segments(segments([(hull_order(outline), True)]), segments([(expected, True)]))
    # Each crease of the near face (x + y + z = 1) joins two others end to end: one closed path.
    [(triangle, closed)] = groups["crease"]
    assert closed and len(triangle) == 3
    near = project(np.eye(3), CUBE_EYE, UP)
    assert same_segments(segments([(triangle, True)]), segments([(near, True)]))
    # The far face's creases run between outline corners, hidden all along (ends within 1.5 px).
    far = project(-np.eye(3), CUBE_EYE, UP)
    hidden = segments(groups["hidden-crease"])
    assert len(hidden) == 3
    for a, b in hidden:
        assert min(np.linalg.norm(a - p) for p in far) < 1.5
        assert min(np.linalg.norm(b - p) for p in far) < 1.5


# -- a torus along its axis: two circles, one path each ----------------------------------------


def test_torus_along_its_axis_is_two_circles(renderer) -> None:
    eye, up = [0.0, 5.0, 0.0], [0.0, 0.0, -1.0]
    preset = ortho("builtin:torus", eye, up)
    preset.scene.mesh.normals = "smooth"
    groups = export(renderer, preset)
    assert len(groups["silhouette"]) == 2
    radii = []
    for points, closed in groups["silhouette"]:
        assert closed and len(points) >= 16
        r = np.linalg.norm(points - CENTRE, axis=1)
        assert np.ptp(r) < 0.1  # a circle (its polygon's corners, moved out by the mitre)
        radii.append(float(r.mean()))
    # Outer equator radius 1, inner 1 - 2 * 0.35; the strokes lie outside the outline: out of
    # the torus, i.e. into the hole for the inner one (64 sides: mitre 1.5 / cos(pi / 64)).
    mitre = 1.5 / math.cos(math.pi / 64)
    assert sorted(radii) == pytest.approx([0.3 * PX - mitre, 1.0 * PX + mitre], abs=0.05)
    assert all(groups[g] == [] for g in ("crease", "border", "material"))


# -- occlusion by another part of the mesh -----------------------------------------------------


def test_the_part_of_an_edge_behind_another_object_is_left_out(renderer) -> None:
    Path(renderer.meshes_dir).mkdir(parents=True, exist_ok=True)
    (Path(renderer.meshes_dir) / "plates.obj").write_text(PLATES)
    eye, up = [0.0, 0.0, 5.0], [0.0, 1.0, 0.0]
    mesh = renderer.mesh("file:plates.obj", None)
    pos = mesh.positions.astype(float)
    back, front = pos[pos[:, 2] < 0], pos[pos[:, 2] > 0]
    groups = export(renderer, ortho("file:plates.obj", eye, up))
    paths = groups["border"]
    assert len(paths) == 2
    [strip] = [p for p, closed in paths if closed]
    assert same_segments(
        segments([(hull_order(strip), True)]),
        segments([(hull_order(project(front, eye, up)), True)]),
    )
    # The square's outline: one open path round three sides and down its left edge to where
    # the strip covers it, and again from below the strip: a gap exactly the strip's height.
    [(square, closed)] = [p for p in paths if not p[1]]
    assert len(square) == 6
    left_x = project(back, eye, up)[:, 0].min()
    strip_y = sorted(project(front, eye, up)[:, 1])
    top_of_gap, bottom_of_gap = strip_y[0], strip_y[-1]
    for end in (square[0], square[-1]):
        assert end[0] == pytest.approx(left_x, abs=0.02)
        assert min(abs(end[1] - top_of_gap), abs(end[1] - bottom_of_gap)) < 1.5
    assert abs(square[0][1] - square[-1][1]) > (bottom_of_gap - top_of_gap) - 3.0


# -- the files ---------------------------------------------------------------------------------


def pdf_strokes(data: bytes) -> tuple[int, list[str], pypdf.PdfReader]:
    reader = pypdf.PdfReader(io.BytesIO(data))
    assert len(reader.pages) == 1
    page = reader.pages[0]
    ops = ContentStream(page.get_contents(), reader).operations
    names = [
        str(g.get_object()["/Name"]) for g in reader.trailer["/Root"]["/OCProperties"]["/OCGs"]
    ]
    return sum(op == b"S" for _, op in ops), names, reader


@pytest.mark.parametrize("hidden", [False, True])
def test_svg_and_pdf_hold_the_same_paths(renderer, hidden) -> None:
    preset = Preset.model_validate_json((PRESETS / "gooch-illustration-part.json").read_text())
    drawing = make_drawing(renderer, preset, hidden=hidden)
    root = ET.fromstring(write_svg(drawing))
    groups = root.findall(f"{SVG}g")
    ids = [g.get("id") for g in groups]
    assert ids[-4:] == ["material", "border", "crease", "silhouette"]  # silhouettes on top
    assert all(
        g.get("class").split()[-1] in ("silhouette", "border", "crease", "material") for g in groups
    )
    assert (len(ids) == 8) == hidden
    silhouette = groups[ids.index("silhouette")]
    assert (silhouette.get("stroke"), silhouette.get("stroke-width")) == ("#000000", "3")
    crease = groups[ids.index("crease")]
    assert (crease.get("stroke"), crease.get("stroke-width")) == ("#ffffff", "2")
    paths = len(root.findall(f".//{SVG}path"))
    assert paths == drawing.path_count() > 5
    strokes, layers, reader = pdf_strokes(write_pdf(drawing))
    assert strokes == paths
    assert layers == ids
    assert [float(v) for v in reader.pages[0].mediabox] == [0, 0, 512, 512]


def test_underlay_is_the_shaded_image_in_both_files(renderer) -> None:
    preset = Preset.model_validate_json((PRESETS / "gooch-illustration-teapot.json").read_text())
    drawing = make_drawing(renderer, preset, underlay=True)
    shaded = renderer.render(preset, target="color").pixels
    assert np.array_equal(drawing.underlay, shaded)
    root = ET.fromstring(write_svg(drawing))
    [image] = root.findall(f"{SVG}image")
    href = image.get("{http://www.w3.org/1999/xlink}href")
    assert href.startswith("data:image/png;base64,")
    reader = pypdf.PdfReader(io.BytesIO(write_pdf(drawing)))
    [xobject] = reader.pages[0]["/Resources"]["/XObject"].values()
    pixels = np.asarray(xobject.get_object().decode_as_image().convert("RGB"))
    assert np.array_equal(pixels, shaded)


# -- against the GPU's explicit-edges layer ----------------------------------------------------


def ink_masks(renderer, preset: Preset) -> tuple[np.ndarray, np.ndarray]:
    svg = write_svg(make_drawing(renderer, preset))
    png = bytes(resvg_py.svg_to_bytes(svg_string=svg.decode()))
    vector = np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))[..., 3] > 127
    renderer.render(preset, target="edge_lines")
    gpu = renderer.read_float(renderer.last_output)[..., 3] > 0.5
    return vector, gpu


def dilate(mask: np.ndarray) -> np.ndarray:
    """One pixel of dilation (3x3), so a half-pixel rasterisation difference is no miss."""
    padded = np.pad(mask, 1)
    h, w = mask.shape
    return np.any([padded[y : y + h, x : x + w] for y in range(3) for x in range(3)], axis=0)


EXPLICIT_PRESETS = [
    "gooch-illustration-part",
    "gooch-illustration-teapot",
    "ink-explicit-edges-part",
    "ink-edge-types-part",
]


@pytest.mark.parametrize("name", EXPLICIT_PRESETS)
def test_svg_ink_matches_the_gpu_render(renderer, name) -> None:
    preset = Preset.model_validate_json((PRESETS / f"{name}.json").read_text())
    vector, gpu = ink_masks(renderer, preset)
    a, b = dilate(vector), dilate(gpu)
    iou = (a & b).sum() / (a | b).sum()
    assert iou >= 0.9, f"{name}: ink IoU {iou:.3f}"


# -- bad input and limits ----------------------------------------------------------------------


def test_a_preset_without_edges_still_gets_its_silhouettes(renderer) -> None:
    doc = (PRESETS / "cel-two-tone-teapot.json").read_text()
    preset = Preset.model_validate_json(doc)
    assert preset.edges == []
    drawing = make_drawing(renderer, preset)
    silhouette = next(g for g in drawing.groups if g.name == "silhouette")
    assert len(silhouette.paths) >= 1
    assert (silhouette.style.color, silhouette.style.width) == (pytest.approx((17 / 255,) * 3), 3.0)


def test_silhouettes_take_the_presets_own_ink(renderer) -> None:
    preset = Preset.model_validate_json((PRESETS / "cel-two-tone-teapot.json").read_text())
    preset.edges = Preset.model_validate(
        {"edges": [{"technique": "shell", "params": {"color": "#ff0000", "width": 5}}]}
    ).edges
    silhouette = next(g for g in make_drawing(renderer, preset).groups if g.name == "silhouette")
    assert (silhouette.style.color, silhouette.style.width) == ((1.0, 0.0, 0.0), 5.0)


def test_too_many_edges_is_refused_naming_the_limit(renderer) -> None:
    preset = Preset.model_validate_json((PRESETS / "gooch-illustration-teapot.json").read_text())
    with pytest.raises(VectorLimitError, match=r"at most 1000 \(TOONLAB_MAX_VECTOR_EDGES\)"):
        make_drawing(renderer, preset, max_edges=1000)


def test_a_drawing_too_long_to_sample_is_refused_naming_the_limit(renderer, monkeypatch) -> None:
    """The drawn edges' length is bounded too (visibility's time grows with it): past the
    limit the export says how long the drawing is and how long it may be."""
    from server.render.vector import visibility

    preset = Preset.model_validate_json((PRESETS / "gooch-illustration-teapot.json").read_text())
    drawing = make_drawing(renderer, preset)  # within the limit
    assert drawing.stats["samples"] > 1000
    monkeypatch.setattr(visibility, "MAX_SAMPLES", 1000)
    with pytest.raises(VectorLimitError, match=r"px long in all; .* at most 500 px of edges"):
        make_drawing(renderer, preset)


def test_non_manifold_edges_are_creases_and_degenerate_faces_make_none(renderer) -> None:
    # A square (two triangles, facing +z) with a fin standing on its diagonal (three faces on
    # one edge) and a zero-area sliver on its bottom edge, seen from below (the fin behind).
    obj = """
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0.5 0.5 1
v 0.5 0 0
f 1 2 3
f 1 3 4
f 1 3 5
f 1 2 6
"""
    Path(renderer.meshes_dir).mkdir(parents=True, exist_ok=True)
    (Path(renderer.meshes_dir) / "fin.obj").write_text(obj)
    eye, up = [0.4, -0.6, -5.0], [0.0, 1.0, 0.0]
    groups = export(renderer, ortho("file:fin.obj", eye, up, silhouettes=False))
    mesh = renderer.mesh("file:fin.obj", None)
    diagonal = project(mesh.positions[[0, 2]].astype(float), eye, up)
    assert same_segments(segments(groups["crease"]), [(diagonal[0], diagonal[1])], tol=0.05)


def test_junctions_pair_straightest_first_all_at_once():
    """chains._join_straightest pairs the ends at every vertex in one vectorised sweep: the
    same pairs as doing each vertex on its own, straightest continuation first (a reference
    written out here), on random junctions of 3 to 8 ends."""
    from server.render.vector import chains

    def one_vertex(ends: np.ndarray, xy: np.ndarray, link: np.ndarray) -> None:
        out = xy[ends ^ 1] - xy[ends]
        out = out / np.maximum(np.hypot(out[:, 0], out[:, 1]), 1e-300)[:, None]
        score = out @ out.T
        i, j = np.triu_indices(len(ends), 1)
        taken: set[int] = set()
        for k in np.argsort(score[i, j], kind="stable"):
            a, b = int(i[k]), int(j[k])
            if a not in taken and b not in taken:
                taken |= {a, b}
                link[ends[a]], link[ends[b]] = ends[b], ends[a]

    rng = np.random.default_rng(7)
    for size in range(3, 9):
        groups = 50
        xy = rng.normal(size=(2 * groups * size, 2))
        ends = (np.arange(groups * size) * 2).reshape(groups, size)  # each piece's start end
        want = np.full(len(xy), -1)
        for row in ends:
            one_vertex(row, xy, want)
        got = np.full(len(xy), -1)
        chains._join_straightest(ends, xy, got)
        assert np.array_equal(got, want), size
