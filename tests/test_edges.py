"""Edge preprocessing (edges.py) and the inking rows built from it (edge_geometry.py).

Counts are known exactly from each mesh's construction; the bad-input cases pin the documented
rules (non-manifold, collapsed and zero-area faces, NaN positions) rather than just "no crash".
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
import trimesh

from server.render.meshes.builtin import load_builtin
from server.render.meshes.edge_geometry import edge_line_rows, expansion_geometry, expansion_rows
from server.render.meshes.edge_table import (
    BORDER,
    CREASE,
    DEGENERATE,
    MATERIAL,
    NONMANIFOLD,
    EdgeClass,
    EdgeTable,
)
from server.render.meshes.edges import CACHE_SIZE, _sort_grouped, clear_edge_cache, edge_table
from server.render.meshes.geometry import weld
from server.render.meshes.loader import parse_mesh_bytes
from server.render.meshes.mesh import MeshData, make_mesh


@cache
def builtin(name: str, detail: int | None = None) -> MeshData:
    return load_builtin(name, detail)


def counts(mesh: MeshData, angle: float = 60.0) -> dict[str, int]:
    return edge_table(mesh, angle).counts()


def clean(edges: int, **classes: int) -> dict[str, int]:
    """The counts dict with every class not named at zero."""
    names = ("border", "crease", "material", "nonmanifold", "degenerate")
    return {"edges": edges} | {n: classes.get(n, 0) for n in names}


# -- built-ins: numbers known exactly ---------------------------------------------------------


def test_cube_has_12_creases_and_no_border() -> None:
    assert counts(builtin("cube", 1)) == clean(18, crease=12)


@pytest.mark.parametrize("n", (1, 2, 3, 5))
def test_cube_at_detail_n(n: int) -> None:
    # 6 faces of n x n quads: V = 6n² + 2, F = 12n², so E = V + F - 2 = 18n²; each of the 12
    # cube edges is split into n segments, and nothing inside a face is creased.
    table = edge_table(builtin("cube", n))
    assert table.counts() == clean(18 * n * n, crease=12 * n)
    # ... and the creases are exactly the edges on the cube's edges: two coordinates at ±max.
    p = builtin("cube", n).positions[table.edges[table.mask(CREASE)]]
    on_edge = (np.isclose(np.abs(p), np.abs(p).max(), atol=1e-6).sum(axis=2) >= 2).all(axis=1)
    assert on_edge.all()


@pytest.mark.parametrize("segments", (3, 4, 8, 32))
def test_tube_has_two_rims_of_border_edges(segments: int) -> None:
    mesh = builtin("tube", segments)
    table = edge_table(mesh)
    # An annulus: V - E + F = 0 with V = 2S, F = 2S, so E = 4S; the rims are 2S of them.
    assert table.counts()["edges"] == 4 * segments
    assert table.counts()["border"] == 2 * segments
    ends = mesh.positions[table.edges[table.mask(BORDER)]][:, :, 1]
    assert np.allclose(np.abs(ends), np.abs(mesh.positions[:, 1]).max(), atol=1e-6)
    # Border edges take n2 = n1.
    border = table.normals[table.mask(BORDER)]
    assert np.array_equal(border[:, 0], border[:, 1])


@pytest.mark.parametrize("detail", (3, 4, 8, 16, 32))
def test_sphere_has_no_crease_at_60(detail: int) -> None:
    assert counts(builtin("sphere", detail)) == clean(counts(builtin("sphere", detail))["edges"])


def test_crease_angle_is_the_angle_between_face_normals() -> None:
    # builtin:sphere at detail 2 is the regular octahedron: its neighbouring face normals are
    # arccos(1/3) = 70.53° apart (the dihedral angle between the faces is 109.47°).
    octahedron = builtin("sphere", 2)
    assert octahedron.triangle_count == 8
    assert counts(octahedron, 70.0)["crease"] == 12
    assert counts(octahedron, 71.0)["crease"] == 0
    assert counts(octahedron)["crease"] == 12  # the default 60°


@pytest.mark.parametrize("detail", (1, 2, 5, 16, None))
def test_part_material_edges_are_the_boss_foot_loop(detail: int | None) -> None:
    # mechanical_part builds one grid of profile rows, each a loop of the same polar angles:
    # max(4d, 8) samples plus the plate's 4 corners (never equal to a sample: the corner angle
    # atan2(0.65, 1) is no multiple of 360°/n). Bands 1-3 (bottom, plate side, plate top) are
    # steel, bands 4-8 brass, so the only steel/brass boundary is row 3, the loop where the boss
    # stands on the plate: one material edge per loop sample, and every band diagonal lies
    # inside one band.
    mesh = builtin("part", detail)
    loop = max(4 * (16 if detail is None else detail), 8) + 4
    table = edge_table(mesh)
    assert table.counts()["material"] == loop
    assert table.counts()["border"] == 0
    material = table.edges[table.mask(MATERIAL)]
    # One closed loop: every vertex on it has two material edges, all at one height.
    assert np.all(np.bincount(material.ravel())[np.unique(material)] == 2)
    assert np.ptp(mesh.positions[material][:, :, 1]) < 1e-6
    # The boss foot is a 90° fold, so each material edge is a crease as well.
    assert np.all(table.mask(CREASE)[table.mask(MATERIAL)])


# -- a small OBJ --------------------------------------------------------------------------------

FOLDED_OBJ = b"""# two unit squares in different usemtl groups, sharing the edge y = 1, z = 0
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 1 1 1
v 0 1 1
usemtl paper
f 1 2 3 4
usemtl card
f 4 3 5 6
"""


def test_obj_two_materials_folded_at_90_degrees() -> None:
    mesh = parse_mesh_bytes(FOLDED_OBJ, "obj", "fold", 1000)
    table = edge_table(mesh)
    # 4 triangles, 6 vertices: each square has 4 sides and 1 diagonal, the fold is shared, so
    # 9 edges; the 6 outer sides are border; the fold (normals +z and -y, 90° apart) is both
    # crease and material; the diagonals are flat and in one group each.
    assert table.counts() == clean(9, border=6, crease=1, material=1)
    fold = np.flatnonzero(table.mask(MATERIAL))
    assert table.classes[fold[0]] == CREASE | MATERIAL
    assert abs(float(table.normals[fold[0], 0] @ table.normals[fold[0], 1])) < 1e-6
    # The fold is a crease for any angle under 90° and none above.
    assert counts(mesh, 89.0)["crease"] == 1
    assert counts(mesh, 91.0)["crease"] == 0


# -- table structure ------------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "detail"), [("cube", 2), ("part", 2), ("teapot", 2), ("tube", 5)])
def test_table_layout(name: str, detail: int) -> None:
    mesh = builtin(name, detail)
    t = edge_table(mesh)
    e = len(t.edges)
    assert t.edges.shape == (e, 2) and t.faces.shape == (e, 2) and t.normals.shape == (e, 2, 3)
    assert t.classes.shape == (e,) and t.uses.shape == (e,)
    # Each undirected edge once.
    assert len(np.unique(np.sort(t.edges, axis=1), axis=0)) == e
    # Every face contributes its three edges: the uses add up to 3F.
    assert int(t.uses.sum()) == 3 * mesh.triangle_count
    interior = t.faces[:, 1] >= 0
    assert np.all(t.faces[interior, 0] < t.faces[interior, 1])  # face order
    assert np.array_equal(interior, t.uses >= 2)
    # edges[e] runs the way its first face runs it; the second face (consistent winding) runs
    # it backwards.
    for k, row in enumerate(t.edges):
        f = list(mesh.faces[t.faces[k, 0]])
        i = f.index(row[0])
        assert f[(i + 1) % 3] == row[1]
        if interior[k]:
            g = list(mesh.faces[t.faces[k, 1]])
            assert g[(g.index(row[1]) + 1) % 3] == row[0]
    # The normals are the faces' unit normals.
    assert np.allclose(t.normals[:, 0], t.face_normal[t.faces[:, 0]])
    assert np.allclose(t.normals[interior, 1], t.face_normal[t.faces[interior, 1]])
    assert np.allclose(np.linalg.norm(t.normals, axis=2), 1.0, atol=1e-6)


def test_cache_per_mesh_and_angle() -> None:
    clear_edge_cache()
    first = edge_table(builtin("cube", 2))
    assert edge_table(builtin("cube", 2)) is first
    assert edge_table(load_builtin("cube", 2)) is first  # same content, same digest
    other = edge_table(builtin("cube", 2), 30.0)
    assert other is not first and other.crease_angle == 30.0
    with pytest.raises(ValueError):
        first.classes[0] = 0  # shared through the cache: read-only
    assert edge_table(builtin("cube", 2), 500.0).crease_angle == 180.0
    with pytest.raises(ValueError, match="crease angle"):
        edge_table(builtin("cube", 2), math.nan)


def test_cache_is_bounded() -> None:
    clear_edge_cache()
    mesh = builtin("cube", 1)
    oldest = edge_table(mesh, 1.0)
    for k in range(CACHE_SIZE):
        edge_table(mesh, 2.0 + k)
    assert edge_table(mesh, 2.0 + CACHE_SIZE - 1) is edge_table(mesh, 2.0 + CACHE_SIZE - 1)
    assert edge_table(mesh, 1.0) is not oldest  # evicted, rebuilt


def test_empty_mesh() -> None:
    mesh = make_mesh(np.zeros((0, 3)), np.zeros((0, 3)))
    table = edge_table(mesh)
    assert table.counts() == clean(0)
    assert edge_line_rows(mesh, table).shape == (0, 10)
    assert expansion_rows(mesh, table).shape == (0, 6)


# -- bad input: documented classes, never an exception --------------------------------------------


def fan_around_edge(extra: list[list[float]], faces: list[list[int]]) -> MeshData:
    base = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    return make_mesh(np.array(base + extra), np.array(faces))


def test_non_manifold_edge_is_a_crease_with_the_first_two_faces() -> None:
    # Three triangles on the edge 0-1 (a "book" of three pages); its first two in face order
    # give its normals, even though the pages 0 and 1 are coplanar (no fold between them).
    mesh = fan_around_edge(
        [[0.5, 1.0, 0.0], [0.5, -1.0, 0.0], [0.5, 0.0, 1.0]], [[0, 1, 2], [1, 0, 3], [0, 1, 4]]
    )
    table = edge_table(mesh)
    assert table.counts() == clean(7, border=6, crease=1, nonmanifold=1)
    (k,) = np.flatnonzero(table.mask(NONMANIFOLD))
    assert table.classes[k] == CREASE | NONMANIFOLD
    assert table.uses[k] == 3 and list(table.faces[k]) == [0, 1]
    assert np.allclose(table.normals[k], [[0, 0, 1], [0, 0, 1]])


def test_material_on_non_manifold_edge_looks_at_every_face() -> None:
    pos = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1]], float)
    mesh = make_mesh(pos, np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]]), np.array([0, 0, 1]))
    table = edge_table(mesh)
    (k,) = np.flatnonzero(table.mask(NONMANIFOLD))
    assert table.classes[k] == CREASE | NONMANIFOLD | MATERIAL


def test_zero_area_face_takes_its_neighbours_normal() -> None:
    # Face 1 has three distinct vertices on one line (zero area): no normal of its own. Its
    # edge with face 0 borrows face 0's normal (no crease); its other two edges are borders
    # whose only face has no normal: DEGENERATE, zero normals, not a crease.
    pos = [[0.5, 1.0, 0.0], [0.5, 0.0, 0.0], [2.0, 0.0, 0.0]]
    mesh = fan_around_edge(pos, [[0, 1, 2], [1, 0, 3], [3, 0, 4]])
    table = edge_table(mesh)
    # Edges: 0-1 (faces 0, 1), 1-2, 2-0, 0-3 (faces 1, 2), 3-1, 0-4, 4-3; five are borders.
    assert table.counts() == clean(7, border=5, degenerate=4)
    shared = np.flatnonzero((table.uses == 2) & (np.sort(table.edges, 1) == [0, 1]).all(1))
    assert len(shared) == 1 and table.classes[shared[0]] == 0
    assert np.allclose(table.normals[shared[0]], [[0, 0, 1], [0, 0, 1]])
    # Face 2 (0, 3, 4) is degenerate too (3 lies on 0-4): the edge 0-3 is shared by two
    # normal-less faces, so it is DEGENERATE without being a border.
    zero = np.flatnonzero(table.mask(DEGENERATE))
    assert len(zero) and not np.any(table.mask(CREASE)[zero])
    assert np.all(table.normals[zero] == 0)
    assert np.allclose(np.linalg.norm(table.normals[~table.mask(DEGENERATE)], axis=2), 1.0)


def test_collapsed_faces_are_skipped() -> None:
    # Faces 1 and 2 repeat a vertex id (a segment, a point): they add no edge, and the edges
    # of face 0 stay three clean borders.
    mesh = fan_around_edge([[0.5, 1.0, 0.0]], [[0, 1, 2], [0, 0, 1], [2, 2, 2]])
    assert counts(mesh) == clean(3, border=3)


def test_nan_positions_have_no_normal_and_raise_nothing() -> None:
    cube = builtin("cube", 1)
    pos = cube.positions.copy()
    pos[0] = np.nan
    mesh = make_mesh(pos, cube.faces)
    table = edge_table(mesh)
    touches = (mesh.faces == 0).any(axis=1)
    assert np.all(table.face_normal[touches] == 0)
    # Topology is unchanged: 18 edges, none a border. An edge between a NaN face and a clean
    # one takes the clean face's normal, so only the cube edges away from vertex 0 can still
    # be creases; edges with only NaN faces are DEGENERATE.
    c = table.counts()
    assert c["edges"] == 18 and c["border"] == 0 and c["nonmanifold"] == 0
    both_nan = touches[table.faces].all(axis=1)
    assert np.array_equal(table.mask(DEGENERATE), both_nan)
    assert not np.any(table.mask(CREASE) & (touches[table.faces].any(axis=1)))
    assert 0 < c["crease"] < 12
    # The GPU rows leave out everything that touches the NaN vertex.
    lines, shell = edge_line_rows(mesh, table), expansion_rows(mesh, table)
    assert np.isfinite(lines).all() and np.isfinite(shell).all()
    assert len(lines) == 2 * int((~(table.edges == 0).any(axis=1)).sum())


def test_t_junction_edges_are_borders() -> None:
    # The top triangle's edge 0-1 runs along the bottom pair's edges 0-3 and 3-1 (vertex 3
    # sits in its middle) without sharing a vertex there: topology sees three borders, as
    # documented, next to the four true outer borders.
    pos = np.array([[0, 0, 0], [2, 0, 0], [1, 1, 0], [1, 0, 0], [1, -1, 0]], float)
    mesh = make_mesh(pos, np.array([[0, 1, 2], [0, 4, 3], [3, 4, 1]]))
    table = edge_table(mesh)
    assert table.counts() == clean(8, border=7)
    edges, classes = table.edges.tolist(), table.classes.tolist()
    by_edge = {tuple(sorted(e)): c for e, c in zip(edges, classes, strict=True)}
    assert by_edge[(0, 1)] == by_edge[(0, 3)] == by_edge[(1, 3)] == BORDER


def test_every_bad_mesh_at_once() -> None:
    rng = np.random.default_rng(7)
    pos = rng.normal(size=(40, 3))
    pos[[3, 17]] = [np.nan, np.inf, 0.0]
    pos[5] = pos[6]  # an unwelded duplicate position
    faces = rng.integers(0, 40, size=(300, 3))  # random soup: collapsed, non-manifold, mixed
    mesh = make_mesh(pos, faces, rng.integers(0, 3, size=300))
    table = edge_table(mesh)
    assert sum(table.counts().values()) > 0
    assert np.isfinite(table.normals).all()
    assert np.isfinite(edge_line_rows(mesh, table)).all()
    assert np.isfinite(expansion_rows(mesh, table)).all()


# -- explicit edge detection rows -----------------------------------------------------------------


@pytest.mark.parametrize(("name", "detail"), [("cube", 1), ("part", 2), ("tube", 6)])
def test_edge_line_rows(name: str, detail: int) -> None:
    mesh = builtin(name, detail)
    t = edge_table(mesh)
    rows = edge_line_rows(mesh, t)
    assert rows.dtype == np.float32 and rows.shape == (2 * len(t.edges), 10)
    pairs = rows.reshape(-1, 2, 10)
    assert np.array_equal(pairs[:, :, 0:3], mesh.positions[t.edges])
    assert np.array_equal(pairs[:, 0, 3:9], pairs[:, 1, 3:9])  # both ends carry both normals
    assert np.allclose(np.linalg.norm(pairs[:, :, 3:6], axis=2), 1.0, atol=1e-6)
    assert np.allclose(np.linalg.norm(pairs[:, :, 6:9], axis=2), 1.0, atol=1e-6)
    assert np.array_equal(pairs[:, 0, 9], t.classes.astype(np.float32))
    border = t.mask(BORDER)
    assert np.array_equal(pairs[border, 0, 3:6], pairs[border, 0, 6:9])


# -- edge expansion rows --------------------------------------------------------------------------


def vertex_fan_sizes(mesh: MeshData) -> int:
    """Triangles in the vertex fans: k - 2 for a vertex with k >= 3 face corners."""
    k = np.bincount(mesh.faces.ravel(), minlength=mesh.vertex_count)
    return int(np.maximum(k - 2, 0).sum())


def icosphere() -> MeshData:
    ico = trimesh.creation.icosphere(subdivisions=2)
    return make_mesh(ico.vertices, ico.faces, name="icosphere")


EXPANDED = [("cube", 1), ("cube", 3), ("sphere", 8), ("part", 2), ("tube", 6), ("teapot", 2)]


def convex_edges(mesh: MeshData, t: EdgeTable) -> np.ndarray:
    """(E,) bool: interior edges whose second face's far corner lies below the first face's
    plane by more than 1e-5 of its distance from the edge (a fold outward; flat and concave
    edges are not), computed from the corners, not from the normals' cross product."""
    convex = np.zeros(t.edge_count, dtype=bool)
    inner = np.flatnonzero(t.uses >= 2)
    tri = mesh.faces[t.faces[inner, 1]]
    u, v = t.edges[inner, 0], t.edges[inner, 1]
    far = tri[np.arange(len(inner)), np.argmax((tri != u[:, None]) & (tri != v[:, None]), axis=1)]
    p = mesh.positions.astype(np.float64)
    run = p[v] - p[u]
    to_far = p[far] - p[u]
    height = (
        to_far
        - (np.einsum("ij,ij->i", to_far, run) / np.einsum("ij,ij->i", run, run))[:, None] * run
    )
    below = -np.einsum("ij,ij->i", t.normals[inner, 0].astype(np.float64), height)
    convex[inner] = below > 1e-5 * np.linalg.norm(height, axis=1)
    return convex


@pytest.mark.parametrize(("name", "detail"), EXPANDED)
def test_expansion_row_counts_and_normals(name: str, detail: int) -> None:
    mesh = builtin(name, detail)
    t = edge_table(mesh)
    rows = expansion_rows(mesh, t)
    faces, quads = 3 * mesh.triangle_count, 6 * int(convex_edges(mesh, t).sum())
    assert rows.dtype == np.float32
    assert len(expansion_rows(mesh, t, fill_vertices=False)) == faces + quads
    assert np.allclose(np.linalg.norm(rows[:, 3:6], axis=1), 1.0, atol=1e-6)
    # Run 1: the faces, corners in mesh order, each with its face normal.
    body = rows[:faces].reshape(-1, 3, 6)
    assert np.array_equal(body[:, :, 0:3], mesh.positions[mesh.faces])
    assert np.array_equal(body[:, :, 3:6], np.repeat(t.face_normal[:, None], 3, axis=1))
    # Run 3: fan triangles, each three copies of one vertex that face outward once offset.
    fans = rows[faces + quads :].reshape(-1, 3, 6)
    assert len(fans) <= vertex_fan_sizes(mesh)
    assert (fans[:, :, 0:3] == fans[:, :1, 0:3]).all()
    assert (np.linalg.det(fans[:, :, 3:6].astype(np.float64)) > 0).all()


def test_a_strictly_convex_mesh_keeps_every_quad_and_fan() -> None:
    mesh = icosphere()
    t = edge_table(mesh)
    rows = expansion_rows(mesh, t)
    assert convex_edges(mesh, t).sum() == t.edge_count
    assert len(rows) == 3 * mesh.triangle_count + 6 * t.edge_count + 3 * vertex_fan_sizes(mesh)


@pytest.mark.parametrize(("name", "detail"), [("cube", 2), ("part", 2), ("teapot", 2)])
def test_indexed_expansion_is_the_face_corners(name: str, detail: int) -> None:
    # Every vertex of the expanded geometry is a face corner with its face normal: the indexed
    # form stores only those (3F rows) and expands to exactly expansion_rows.
    mesh = builtin(name, detail)
    t = edge_table(mesh)
    rows, indices = expansion_geometry(mesh, t)
    assert rows.shape == (3 * mesh.triangle_count, 6) and indices.dtype == np.uint32
    assert indices.max() < len(rows) and len(indices) % 3 == 0
    assert np.array_equal(rows[indices], expansion_rows(mesh, t))


@pytest.mark.parametrize(("name", "detail"), [("part", 2), ("teapot", 2)])
def test_concave_edges_get_no_quad(name: str, detail: int) -> None:
    # A concave edge's offset faces cross: a quad joining them would be inside out, facing
    # away from the eye in front of a surface that faces it, and drawn as ink there.
    mesh = builtin(name, detail)
    t = edge_table(mesh)
    convex = convex_edges(mesh, t)
    assert (~convex & (t.uses >= 2)).sum() > 0  # the mesh has some
    faces = 3 * mesh.triangle_count
    quads = expansion_rows(mesh, t, fill_vertices=False)[faces:].reshape(-1, 6, 6)
    joined = {(tuple(q[1, 0:3]), tuple(q[0, 0:3])) for q in quads}  # (u, v) of each quad
    p = mesh.positions
    expected = {(tuple(p[u]), tuple(p[v])) for u, v in t.edges[convex]}
    assert joined == expected


@pytest.mark.parametrize(("name", "detail"), [("cube", 2), ("part", 2)])
def test_quads_join_the_two_offset_edges(name: str, detail: int) -> None:
    mesh = builtin(name, detail)
    t = edge_table(mesh)
    faces = 3 * mesh.triangle_count
    inner = convex_edges(mesh, t)
    quads = expansion_rows(mesh, t, fill_vertices=False)[faces:].reshape(-1, 6, 6)
    u, v = mesh.positions[t.edges[inner, 0]], mesh.positions[t.edges[inner, 1]]
    na, nb = t.normals[inner, 0], t.normals[inner, 1]
    expected = [(v, na), (u, na), (u, nb), (v, na), (u, nb), (v, nb)]
    for k, (p, n) in enumerate(expected):
        assert np.array_equal(quads[:, k, 0:3], p) and np.array_equal(quads[:, k, 3:6], n)


def offset_shell(rows: np.ndarray, thickness: float) -> MeshData:
    moved = rows[:, 0:3].astype(np.float64) + thickness * rows[:, 3:6]
    return weld(make_mesh(moved, np.arange(len(rows)).reshape(-1, 3)))


@pytest.mark.parametrize(
    "mesh", [icosphere(), builtin("cube", 1), builtin("sphere", 8)], ids=lambda m: m.name
)
def test_expanded_shell_is_closed_and_wound_outwards(mesh: MeshData) -> None:
    # Moved by its offsets, the rows of a closed convex mesh form one closed surface wound
    # counter-clockwise from outside: after welding, every edge is used once each way (quads
    # between coplanar faces and fan triangles between equal normals collapse and are
    # dropped), and every triangle faces away from the centre. Culling front faces then draws
    # the back half of the shell: the outline.
    shell = offset_shell(expansion_rows(mesh, edge_table(mesh)), 0.05)
    directed = np.concatenate(
        [shell.faces[:, [0, 1]], shell.faces[:, [1, 2]], shell.faces[:, [2, 0]]]
    )
    _, uses = np.unique(directed, axis=0, return_counts=True)
    _, undirected = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert np.all(uses == 1) and np.all(undirected == 2)
    p = shell.positions.astype(np.float64)[shell.faces]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.all(np.einsum("ij,ij->i", normal, p.mean(axis=1)) > 0)
    # Without the fans the shell has holes at the vertices (where three or more normals meet).
    holes = offset_shell(expansion_rows(mesh, edge_table(mesh), fill_vertices=False), 0.05)
    directed = np.concatenate(
        [holes.faces[:, [0, 1]], holes.faces[:, [1, 2]], holes.faces[:, [2, 0]]]
    )
    _, undirected = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert np.any(undirected == 1)


def test_edge_class_bits_are_distinct_flags() -> None:
    bits = [int(c) for c in EdgeClass]
    assert bits == [1, 2, 4, 8, 16]
    assert {BORDER, CREASE, MATERIAL, NONMANIFOLD, DEGENERATE} == set(EdgeClass)
    assert isinstance(edge_table(builtin("cube", 1)), EdgeTable)


@pytest.mark.parametrize("seed", range(5))
def test_grouped_sort_matches_a_stable_sort(seed: int) -> None:
    # The table sorts with an unstable argsort and repairs the order of equal keys; it must
    # give exactly what a stable sort gives (equal keys in index order: faces in face order).
    rng = np.random.default_rng(seed)
    key = rng.integers(0, 3000, size=10_000)  # runs of 1 to ~10 equal keys
    assert np.array_equal(_sort_grouped(key), np.argsort(key, kind="stable"))
    pairs = np.repeat(rng.permutation(5000), 2)  # the manifold case: every key twice
    assert np.array_equal(_sort_grouped(pairs), np.argsort(pairs, kind="stable"))
