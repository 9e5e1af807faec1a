"""User meshes through trimesh: formats, material groups, welding, normals, limits."""

from __future__ import annotations

import io

import numpy as np
import pytest
import trimesh

from server.render.meshes.builtin import load_builtin
from server.render.meshes.geometry import corner_normals, index_rows, vertex_rows, weld
from server.render.meshes.loader import MeshError, parse_mesh_bytes, resolve_mesh
from server.render.meshes.mesh import make_mesh

TWO_MATERIAL_OBJ = b"""v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
v 2 1 0
usemtl red
f 1 2 3
f 1 3 4
usemtl blue
f 2 5 6
f 2 6 3
"""


def test_obj_usemtl_groups_become_material_ids():
    mesh = parse_mesh_bytes(TWO_MATERIAL_OBJ, "obj", "two", 1000)
    assert mesh.triangle_count == 4
    assert sorted(set(mesh.face_material.tolist())) == [0, 1]
    assert len(mesh.material_names) == 2
    # Welded by position: the two squares share their middle edge (6 distinct positions).
    assert mesh.vertex_count == 6
    # Normalised to the unit sphere.
    assert np.isclose(np.linalg.norm(mesh.positions, axis=1).max(), 1.0, atol=1e-6)


@pytest.mark.parametrize("fmt", ["ply", "stl", "glb", "obj"])
def test_formats_round_trip_through_trimesh(fmt):
    box = trimesh.creation.box()
    data = box.export(file_type=fmt)
    data = data.encode() if isinstance(data, str) else data
    mesh = parse_mesh_bytes(data, fmt, "box", 1000)
    assert mesh.triangle_count == 12
    # STL stores unshared triangles: welding must restore the 8 corners.
    assert mesh.vertex_count == 8


def test_garbage_and_limits_are_clear_errors():
    with pytest.raises(MeshError, match="triangles"):
        parse_mesh_bytes(trimesh.creation.icosphere(3).export(file_type="ply"), "ply", "x", 100)
    with pytest.raises(MeshError):
        parse_mesh_bytes(b"\x00\x01 not a mesh at all", "glb", "x", 100)
    with pytest.raises(MeshError, match="no triangles|could not read"):
        parse_mesh_bytes(b"v 0 0 0\n", "obj", "x", 100)
    with pytest.raises(MeshError, match="unsupported"):
        parse_mesh_bytes(b"", "fbx", "x", 100)


def test_resolve_confines_names_to_their_folder(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "secret.obj").write_bytes(TWO_MATERIAL_OBJ)
    with pytest.raises(MeshError, match="not found"):
        resolve_mesh("file:../secret.obj", None, tmp_path / "meshes", tmp_path, 1000)
    (tmp_path / "meshes" / "two.obj").write_bytes(TWO_MATERIAL_OBJ)
    assert resolve_mesh("file:two.obj", None, tmp_path / "meshes", tmp_path, 1000).triangle_count


def test_builtin_errors():
    with pytest.raises(KeyError, match="known"):
        load_builtin("dodecahedron", None)
    with pytest.raises(ValueError, match="at most"):
        load_builtin("teapot", 400)


def test_weld_merges_split_vertices_and_drops_degenerates():
    pos = np.array(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0]], float
    )
    faces = np.array([[0, 1, 2], [3, 4, 5], [0, 6, 1]])
    mesh = weld(make_mesh(pos, faces))
    assert mesh.vertex_count == 4 and mesh.triangle_count == 2


def test_cube_normals_smooth_flat_and_auto():
    cube = load_builtin("cube", 1)
    flat = corner_normals(cube, 0.0)
    smooth = corner_normals(cube, 180.0)
    auto = corner_normals(cube, 30.0)
    axis_aligned = np.isclose(np.abs(flat).max(axis=2), 1.0)
    assert axis_aligned.all()
    # Smooth normals at a cube corner point along the diagonal.
    assert np.allclose(np.abs(smooth), 1 / np.sqrt(3), atol=1e-6)
    # Auto at 30°: the 90° creases split, so each corner keeps its face's normal.
    assert np.allclose(auto, flat)


def test_sphere_smooth_normals_point_outward():
    sphere = load_builtin("sphere", 24)
    rows = vertex_rows(sphere, "smooth")
    pos, normal = rows[:, 0:3], rows[:, 3:6]
    radial = pos / np.linalg.norm(pos, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", radial, normal).min() > 0.99
    assert rows.shape == (sphere.triangle_count * 3, 10)  # then u, v, 1: the sphere has UVs


def test_material_ids_reach_the_vertex_rows():
    part = load_builtin("part", None)
    rows = vertex_rows(part, "flat")
    assert set(np.unique(rows[:, 6]).tolist()) == {0.0, 1.0}
    assert part.material_names == ("steel", "brass")


def test_indexing_shares_identical_corners_and_draws_the_same_triangles():
    teapot = load_builtin("teapot", 8)
    for normals, at_most in (("smooth", 0.3), ("flat", 1.0)):
        rows = vertex_rows(teapot, normals)
        vertices, indices = index_rows(rows)
        assert indices.dtype == np.uint32 and len(indices) == len(rows)
        assert np.array_equal(vertices[indices], rows)  # the same corners, bit for bit
        assert len(np.unique(vertices, axis=0)) == len(vertices)
        assert len(vertices) <= at_most * len(rows), normals
    # Flat normals: corners of faces meeting at an angle stay apart; smooth ones are shared
    # (a welded closed mesh has about half as many vertices as triangles).
    smooth, _ = index_rows(vertex_rows(teapot, "smooth"))
    assert len(smooth) < 0.6 * teapot.triangle_count + 100
    # Different material ids at one position are different vertices.
    part = load_builtin("part", None)
    vertices, indices = index_rows(vertex_rows(part, "smooth"))
    assert np.array_equal(vertices[indices], vertex_rows(part, "smooth"))


def test_io_object_accepted_by_trimesh_for_gltf_text():
    scene = trimesh.Scene([trimesh.creation.box()])
    data = scene.export(file_type="glb")
    assert parse_mesh_bytes(io.BytesIO(data).getvalue(), "glb", "b", 100).triangle_count == 12
