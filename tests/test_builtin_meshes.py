"""Built-in meshes: counts, validity, fit, winding, topology and the teapot data itself."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

from server.render.meshes.builtin import BUILTIN_MESHES, load_builtin
from server.render.meshes.catalog import DETAIL_LIMITS
from server.render.meshes.mesh import MeshData
from server.render.meshes.teapot_data import TEAPOT_PATCHES, TEAPOT_VERTICES

NAMES = ("sphere", "torus", "cube", "cylinder", "teapot", "part", "tube")
CLOSED = ("sphere", "torus", "cube", "cylinder", "part")  # the teapot has open ends, see below
DETAILS = (None, 1, 2, 5)


def expected_triangles(name: str, detail: int | None) -> int:
    """Counts from each builder's docstring (minimum segment counts keep low details valid)."""
    defaults = {"sphere": 32, "torus": 32, "cube": 1, "cylinder": 32, "teapot": 8, "part": 16}
    defaults["tube"] = 32
    d = defaults[name] if detail is None else detail
    if name == "sphere":
        return 2 * max(2 * d, 3) * (max(d, 2) - 1)
    if name == "torus":
        return 2 * max(2 * d, 3) * max(d, 3)
    if name == "cube":
        return 12 * d * d
    if name == "cylinder":
        return 4 * max(d, 3)
    if name == "tube":  # the cylinder without its two cap fans
        return 2 * max(d, 3)
    if name == "teapot":  # the 8 patches at the lid tip and bottom centre lose d triangles each
        # At detail 1 the 2 spout-tip patches are single quads with collinear corners: dropped.
        return 52 if d == 1 else 32 * d * d * 2 - 8 * d
    # part: 8 bands around a loop of max(4d, 8) angles + 4 plate corners; 2 bands are fans
    return 14 * (max(4 * d, 8) + 4)


@cache
def mesh(name: str, detail: int | None = None) -> MeshData:
    return load_builtin(name, detail)


def face_normals(m: MeshData) -> tuple[np.ndarray, np.ndarray]:
    """(unit normals, centroids) per face, in float64."""
    p = m.positions.astype(np.float64)[m.faces]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True), p.mean(axis=1)


def signed_volume(m: MeshData) -> float:
    p = m.positions.astype(np.float64)[m.faces]
    return float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6)


def edge_use(m: MeshData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(undirected edges, faces using each, max uses of any directed edge)."""
    directed = np.concatenate([m.faces[:, [0, 1]], m.faces[:, [1, 2]], m.faces[:, [2, 0]]])
    edges, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    _, directed_counts = np.unique(directed, axis=0, return_counts=True)
    return edges, counts, directed_counts


def edge_faces(m: MeshData) -> np.ndarray:
    """(E, 2) the two faces of each interior edge (for manifold meshes)."""
    directed = np.concatenate([m.faces[:, [0, 1]], m.faces[:, [1, 2]], m.faces[:, [2, 0]]])
    face = np.tile(np.arange(len(m.faces)), 3)
    key = np.sort(directed, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, face = key[order], face[order]
    pair = (key[1:] == key[:-1]).all(axis=1)
    return np.stack([face[:-1][pair], face[1:][pair]], axis=1)


# -- every mesh ------------------------------------------------------------------------------


@pytest.mark.parametrize("detail", DETAILS)
@pytest.mark.parametrize("name", NAMES)
def test_triangle_count(name: str, detail: int | None) -> None:
    assert mesh(name, detail).triangle_count == expected_triangles(name, detail)


@pytest.mark.parametrize("detail", DETAILS)
@pytest.mark.parametrize("name", NAMES)
def test_faces_valid_and_not_degenerate(name: str, detail: int | None) -> None:
    m = mesh(name, detail)
    assert m.positions.dtype == np.float32 and m.faces.dtype == np.int32
    assert m.faces.min() >= 0 and m.faces.max() < m.vertex_count
    f = m.faces
    assert np.all((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2]))
    p = m.positions.astype(np.float64)[f]
    area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1) / 2
    assert area.min() > 1e-9
    assert len(np.unique(f)) == m.vertex_count  # no stray vertices


@pytest.mark.parametrize("detail", DETAILS)
@pytest.mark.parametrize("name", NAMES)
def test_welded(name: str, detail: int | None) -> None:
    keys = np.round(mesh(name, detail).positions.astype(np.float64) * 1e6).astype(np.int64)
    assert len(np.unique(keys, axis=0)) == len(keys)


@pytest.mark.parametrize("detail", DETAILS)
@pytest.mark.parametrize("name", NAMES)
def test_fits_unit_sphere(name: str, detail: int | None) -> None:
    p = mesh(name, detail).positions.astype(np.float64)
    centre = (p.min(axis=0) + p.max(axis=0)) / 2
    assert np.allclose(centre, 0.0, atol=1e-6)
    radius = np.linalg.norm(p - centre, axis=1).max()
    assert 0.9 <= radius <= 1 + 1e-5


@pytest.mark.parametrize("name", NAMES)
def test_positive_signed_volume(name: str) -> None:
    # Meaningful for the closed ones; for the teapot (open) it still shows the outward winding.
    for detail in DETAILS:
        assert signed_volume(mesh(name, detail)) > 0


@pytest.mark.parametrize(
    ("name", "volume"),
    [
        ("sphere", 4 / 3 * math.pi),
        ("torus", 2 * math.pi**2 * 0.65 * 0.35**2),
        ("cube", (2 / math.sqrt(3)) ** 3),
        ("cylinder", math.pi * 0.5 * math.sqrt(2)),
    ],
)
def test_volume_close_to_analytic(name: str, volume: float) -> None:
    assert signed_volume(mesh(name)) == pytest.approx(volume, rel=0.02)


@pytest.mark.parametrize("detail", DETAILS)
@pytest.mark.parametrize("name", CLOSED)
def test_closed_manifold_consistently_oriented(name: str, detail: int | None) -> None:
    _, counts, directed_counts = edge_use(mesh(name, detail))
    assert np.all(counts == 2)  # every undirected edge has exactly two faces
    assert np.all(directed_counts == 1)  # ... traversed once each way: consistent winding


def test_mesh_names() -> None:
    assert {n: mesh(n).name for n in NAMES} == {n: n for n in NAMES}


# -- outward normals at known places ---------------------------------------------------------


def test_sphere_normals_point_out() -> None:
    n, c = face_normals(mesh("sphere"))
    assert np.all(np.einsum("ij,ij->i", n, c / np.linalg.norm(c, axis=1, keepdims=True)) > 0.99)
    assert n[np.argmax(c[:, 1])] @ (0, 1, 0) > 0.99
    assert n[np.argmin(c[:, 1])] @ (0, -1, 0) > 0.99


def test_torus_normals_point_out() -> None:
    n, c = face_normals(mesh("torus"))
    for axis in (np.eye(3)[0], -np.eye(3)[0], np.eye(3)[2], np.eye(3)[1], -np.eye(3)[1]):
        assert n[np.argmax(c @ axis)] @ axis > 0.95
    # Towards the tube's own centre line: normals point away from the core circle.
    core = c * [1, 0, 1]
    core = 0.65 * core / np.linalg.norm(core, axis=1, keepdims=True)
    assert np.all(np.einsum("ij,ij->i", n, c - core) > 0)


@pytest.mark.parametrize("detail", (1, 3))
def test_cube_normals_point_out(detail: int) -> None:
    n, c = face_normals(mesh("cube", detail))
    side = np.argmax(np.abs(c), axis=1)
    expected = np.zeros_like(c)
    expected[np.arange(len(c)), side] = np.sign(c[np.arange(len(c)), side])
    assert np.allclose(n, expected, atol=1e-6)


def test_cylinder_normals_point_out() -> None:
    n, c = face_normals(mesh("cylinder"))
    top, bottom = c[:, 1] > 0.7, c[:, 1] < -0.7  # cap fans (half-height is 0.707)
    assert np.allclose(n[top], (0, 1, 0), atol=1e-6)
    assert np.allclose(n[bottom], (0, -1, 0), atol=1e-6)
    side = ~(top | bottom)
    radial = c[side] * [1, 0, 1]
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    assert np.all(np.einsum("ij,ij->i", n[side], radial) > 0.99)


def test_part_normals_point_out() -> None:
    m = mesh("part")
    n, c = face_normals(m)
    y = m.positions[:, 1]
    bottom = np.isclose(c[:, 1], y.min(), atol=1e-6)
    assert bottom.any() and np.allclose(n[bottom], (0, -1, 0), atol=1e-6)
    top = np.isclose(c[:, 1], y.max(), atol=1e-6)  # boss top annulus
    assert top.any() and np.allclose(n[top], (0, 1, 0), atol=1e-6)
    assert n[np.argmax(c[:, 0])] @ (1, 0, 0) > 0.99  # plate side
    assert n[np.argmin(c[:, 2])] @ (0, 0, -1) > 0.99
    # The bore floor: horizontal faces near the axis, below the top, facing up (into the bore).
    floor = (np.hypot(c[:, 0], c[:, 2]) < 0.13) & (c[:, 1] < y.max() - 0.05)  # bore r ~0.16
    assert floor.any() and np.allclose(n[floor], (0, 1, 0), atol=1e-6)


def test_teapot_normals_point_out() -> None:
    m = mesh("teapot")
    n, c = face_normals(m)
    assert n[np.argmax(c[:, 1])] @ (0, 1, 0) > 0.9  # lid knob
    assert n[np.argmin(c[:, 1])] @ (0, -1, 0) > 0.9  # bottom
    assert n[np.argmin(c[:, 0])] @ (-1, 0, 0) > 0.9  # outside of the handle
    assert n[np.argmax(c[:, 2])] @ (0, 0, 1) > 0.9  # body side
    assert n[np.argmin(c[:, 2])] @ (0, 0, -1) > 0.9


# -- the machined part -----------------------------------------------------------------------


def test_part_materials_and_creases() -> None:
    m = mesh("part")
    assert m.material_names == ("steel", "brass")
    assert set(np.unique(m.face_material).tolist()) == {0, 1}
    pairs = edge_faces(m)
    n, c = face_normals(m)
    cos = np.einsum("ij,ij->i", n[pairs[:, 0]], n[pairs[:, 1]])
    assert (cos < math.cos(math.radians(60))).sum() > 0
    # Material boundary: steel meets brass along the boss foot, a 90° (concave) crease.
    boundary = m.face_material[pairs[:, 0]] != m.face_material[pairs[:, 1]]
    assert boundary.any()
    assert np.allclose(cos[boundary], 0.0, atol=1e-6)
    # ... all at one height (the plate's top face), with every brass face above it.
    shared = np.intersect1d(m.faces[pairs[boundary, 0]], m.faces[pairs[boundary, 1]])
    foot = m.positions[shared, 1]
    assert np.ptp(foot) < 1e-6
    assert np.all(c[m.face_material == 1][:, 1] > foot[0])
    assert np.all(c[m.face_material == 0][:, 1] < foot[0] + 1e-6)


# -- the teapot ------------------------------------------------------------------------------


def test_teapot_data_counts() -> None:
    assert len(TEAPOT_PATCHES) == 32
    assert all(len(p) == 16 for p in TEAPOT_PATCHES)
    assert len(TEAPOT_VERTICES) == 306
    assert all(len(v) == 3 for v in TEAPOT_VERTICES)
    flat = [i for p in TEAPOT_PATCHES for i in p]
    assert min(flat) == 0 and max(flat) == 305  # 0-based


def test_teapot_data_symmetric() -> None:
    # The whole teapot is mirror-symmetric in y (data frame): a cheap guard against typos.
    verts = {tuple(v) for v in TEAPOT_VERTICES}
    assert all((x, -y if y else y, z) in verts for x, y, z in TEAPOT_VERTICES)


@pytest.mark.parametrize("detail", (4, 8))
def test_teapot_topology(detail: int) -> None:
    """Honest report: no non-manifold edge, consistent winding, and open boundaries.

    The data leaves a gap between lid and rim (two loops of 4d edges), and the spout and handle
    are open tubes pushed into the body (two loops of 2d edges each): 16d boundary edges.
    """
    _, counts, directed_counts = edge_use(mesh("teapot", detail))
    assert counts.max() == 2
    assert np.all(directed_counts == 1)
    assert (counts == 1).sum() == 16 * detail


def test_teapot_shape() -> None:
    m = mesh("teapot")
    assert 3000 < m.triangle_count <= 32 * 8 * 8 * 2
    extent = np.ptp(m.positions, axis=0)
    assert extent[1] < extent[0]  # wider (spout to handle) than tall
    assert extent[2] < extent[0]
    # Spout along +X, handle along -X: the spout's tip is higher than the handle's far side.
    p = m.positions
    assert p[np.argmax(p[:, 0]), 1] > p[np.argmin(p[:, 0]), 1]


# -- registry --------------------------------------------------------------------------------


def test_registry() -> None:
    assert set(BUILTIN_MESHES) == set(NAMES)
    assert DETAIL_LIMITS == (1, 512)
    assert load_builtin("sphere", None).triangle_count == expected_triangles("sphere", None)


def test_unknown_name_lists_known_ones() -> None:
    with pytest.raises(KeyError, match="sphere"):
        load_builtin("dodecahedron", None)


@pytest.mark.parametrize("detail", (0, -1, 513))
def test_detail_out_of_limits(detail: int) -> None:
    with pytest.raises(ValueError):
        load_builtin("sphere", detail)


def test_detail_limits_inclusive() -> None:
    assert load_builtin("cube", DETAIL_LIMITS[0]).triangle_count == 12
    assert load_builtin("cylinder", DETAIL_LIMITS[1]).triangle_count == 4 * 512
