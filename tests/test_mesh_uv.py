"""Texture coordinates: read from glTF (TEXCOORD_0) and OBJ (vt), built for the sphere and the
torus, kept per triangle corner through welding (the topology the edge techniques use does not
see them), carried through the disk cache and drawn (hatching's projection "uv")."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

from server.render.gpu_cache import GpuCache
from server.render.meshes import disk_cache, loader
from server.render.meshes.builtin import load_builtin
from server.render.meshes.edges import edge_table
from server.render.meshes.geometry import prepare
from server.render.meshes.loader import read_mesh_file
from server.render.meshes.mesh import MeshError, make_mesh

from .helpers import ortho_sphere

# A 0.6 x 0.8 half-size rectangle in z = 0 split into 2 x 2 quads: its corners are at distance
# exactly 1 from its centre, so normalising leaves its positions as they are.
_X, _Y = np.meshgrid([-0.6, 0.0, 0.6], [-0.8, 0.0, 0.8])
GRID = np.stack([_X.ravel(), _Y.ravel(), np.zeros(9)], -1)
GRID_FACES = np.array(
    [[r * 3 + c, r * 3 + c + 1, r * 3 + c + 4] for r in range(2) for c in range(2)]
    + [[r * 3 + c, r * 3 + c + 4, r * 3 + c + 3] for r in range(2) for c in range(2)]
)


def glb(positions: np.ndarray, faces: np.ndarray, uv: np.ndarray | None) -> bytes:
    """A one-primitive GLB: POSITION, indices and, given ``uv``, TEXCOORD_0."""
    arrays = [positions.astype("<f4"), faces.astype("<u4").ravel()]
    if uv is not None:
        arrays.append(uv.astype("<f4"))
    blobs = [a.tobytes() for a in arrays]
    offsets = np.cumsum([0] + [len(b) for b in blobs])
    views = [
        {"buffer": 0, "byteOffset": int(o), "byteLength": len(b)}
        for o, b in zip(offsets, blobs, strict=False)
    ]
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3"},
        {"bufferView": 1, "componentType": 5125, "count": faces.size, "type": "SCALAR"},
    ]
    attributes = {"POSITION": 0}
    if uv is not None:
        accessors.append({"bufferView": 2, "componentType": 5126, "count": len(uv), "type": "VEC2"})
        attributes["TEXCOORD_0"] = 2
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": int(offsets[-1])}],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": [{"primitives": [{"attributes": attributes, "indices": 1}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
    }
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    binary = b"".join(blobs)
    binary += b"\0" * (-len(binary) % 4)
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
    chunks += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def seamed_grid() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The grid with its centre vertex given twice (two UVs: a seam through it), as a file
    with a UV seam stores it; the UVs elsewhere are the positions' (x, y)."""
    positions = np.concatenate([GRID, GRID[4:5]])
    uv = positions[:, :2].copy()
    uv[9] += (0.25, 0.0)
    faces = GRID_FACES.copy()
    faces[4:][faces[4:] == 4] = 9  # the second half of the triangles uses the copy
    return positions, faces, uv


def test_gltf_texcoords_survive_welding_per_corner_and_leave_the_topology_be():
    positions, faces, uv = seamed_grid()
    with_uv = read_mesh_file(glb(positions, faces, uv), "glb", "grid", 1000).mesh
    without = read_mesh_file(glb(positions, faces, None), "glb", "grid", 1000).mesh
    assert without.uv is None
    # Welded by position: the centre's two copies are one vertex with or without UVs ...
    assert with_uv.vertex_count == without.vertex_count == 9
    np.testing.assert_array_equal(with_uv.faces, without.faces)
    np.testing.assert_array_equal(with_uv.positions, without.positions)
    # ... while each corner keeps the UV its file gave it (the seam's two sides differ).
    assert with_uv.uv is not None
    np.testing.assert_allclose(with_uv.uv, uv[faces], atol=1e-7)
    # The edge classes (what every edge technique draws) are the UV-less mesh's.
    a, b = edge_table(with_uv, 30.0), edge_table(without, 30.0)
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.classes, b.classes)
    assert with_uv.digest() != without.digest()


def test_texcoords_of_another_count_are_refused_by_name():
    with pytest.raises(MeshError, match="TEXCOORD_0 is not one VEC2 a vertex"):
        read_mesh_file(glb(GRID, GRID_FACES, GRID[:5, :2]), "glb", "grid", 1000)


def test_turning_a_mesh_upright_keeps_its_uvs():
    positions, faces, uv = seamed_grid()
    mesh = read_mesh_file(glb(positions, faces, uv), "glb", "grid", 1000).mesh
    turned = loader.upright(mesh, "z")
    assert turned.uv is not None
    np.testing.assert_array_equal(turned.uv, mesh.uv)


def test_obj_vt_are_read_per_corner():
    obj = b"""v -0.6 -0.8 0
v 0.6 -0.8 0
v 0.6 0.8 0
v -0.6 0.8 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vt 0.5 0.5
f 1/1 2/2 3/3
f 1/5 3/3 4/4
"""
    mesh = read_mesh_file(obj, "obj", "quad", 1000).mesh
    assert mesh.vertex_count == 4  # vertex 1 with two UVs is one vertex
    assert mesh.uv is not None
    by_position = {
        tuple(np.round(p.astype(np.float64), 3).tolist()): tuple(t.tolist())
        for p, t in zip(
            mesh.positions[mesh.faces].reshape(-1, 3), mesh.uv.reshape(-1, 2), strict=True
        )
        if not (p[0] < 0 and p[1] < 0)
    }
    assert by_position == {
        (0.6, -0.8, 0.0): (1.0, 0.0),
        (0.6, 0.8, 0.0): (1.0, 1.0),
        (-0.6, 0.8, 0.0): (0.0, 1.0),
    }
    corner0 = sorted(tuple(mesh.uv[f][list(mesh.faces[f]).index(0)].tolist()) for f in range(2))
    assert corner0 == [(0.0, 0.0), (0.5, 0.5)]


def test_ply_texture_coordinates_are_read():
    ply = b"""ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
property float s
property float t
element face 1
property list uchar int vertex_indices
end_header
0 0 0 0.1 0.2
1 0 0 0.3 0.4
0 1 0 0.5 0.6
3 0 1 2
"""
    mesh = read_mesh_file(ply, "ply", "tri", 10).mesh
    assert mesh.uv is not None
    np.testing.assert_allclose(mesh.uv[0], [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]], atol=1e-7)


def test_a_mesh_has_uvs_only_where_every_part_has_them():
    """A part without UVs would read (0, 0) at every corner: then the mesh has none."""
    faces = [np.array([[0, 1, 2]]), np.array([[0, 1, 2]])]
    uv = np.arange(6, dtype=np.float64).reshape(3, 2)
    np.testing.assert_array_equal(loader._corner_uv([uv, uv], faces)[1], uv)
    assert loader._corner_uv([uv, None], faces) is None
    assert loader._corner_uv([None, None], faces) is None


@pytest.mark.parametrize(("name", "span"), [("sphere", (2.0, 1.0)), ("torus", (1.0, 2.0))])
def test_builtin_uvs_are_analytic_and_keep_every_other_vertex_value(name, span):
    mesh = load_builtin(name, 16)
    assert mesh.uv is not None
    p = mesh.positions[mesh.faces].astype(np.float64)
    if name == "sphere":  # v = theta / pi, from the pole at +Y
        np.testing.assert_allclose(
            mesh.uv[..., 1],
            np.arctan2(np.hypot(p[..., 0], p[..., 2]), p[..., 1]) / np.pi,
            atol=1e-5,
        )
    assert mesh.uv.min() == 0.0 and tuple(mesh.uv.reshape(-1, 2).max(axis=0)) == span
    # The rows the other shaders read (position, normal, material) are the UV-less mesh's,
    # corner by corner: their pixels do not change.
    plain = make_mesh(mesh.positions, mesh.faces, mesh.face_material, mesh.material_names, name)
    for normals in ("smooth", "flat", "auto"):
        rows, idx = prepare(mesh, normals)
        plain_rows, plain_idx = prepare(plain, normals)
        assert rows.shape[1] == 10 and plain_rows.shape[1] == 7
        np.testing.assert_array_equal(rows[idx, :7], plain_rows[plain_idx])
        np.testing.assert_array_equal(rows[idx, 7:9].reshape(-1, 3, 2), mesh.uv)
        assert (rows[:, 9] == 1.0).all()


def test_uvs_travel_through_the_disk_cache_and_its_key(tmp_path):
    positions, faces, uv = seamed_grid()
    mesh = read_mesh_file(glb(positions, faces, uv), "glb", "grid", 1000).mesh
    plain = read_mesh_file(glb(positions, faces, None), "glb", "grid", 1000).mesh
    disk_cache.configure(tmp_path / "prepared")
    try:
        store = disk_cache.active()
        assert store is not None
        first = GpuCache.mesh_arrays(mesh, "smooth", 30.0)
        assert len(list((tmp_path / "prepared").iterdir())) == 1
        again = GpuCache.mesh_arrays(mesh, "smooth", 30.0)  # read back from the entry
        for a, b in zip(first, again, strict=True):
            np.testing.assert_array_equal(a, b)
        rows, idx = again
        np.testing.assert_allclose(rows[idx, 7:9].reshape(-1, 3, 2), uv[faces], atol=1e-7)
        # The UV-less twin has its own entry with 7-float rows.
        plain_rows, _ = GpuCache.mesh_arrays(plain, "smooth", 30.0)
        assert plain_rows.shape[1] == 7
        assert len(list((tmp_path / "prepared").iterdir())) == 2
        # An entry of 7-float rows stored under the UV mesh's key is refused, not served.
        key = store.key(mesh, "smooth", 30.0)
        store.put(key, *prepare(plain, "smooth"))
        assert store.get(key) is None
        # ... and so is a row without its has-UV flag.
        bad = rows.copy()
        bad[0, 9] = 0.0
        store.put(key, bad, idx)
        assert store.get(key) is None
    finally:
        disk_cache.configure(None)


def _hatched(renderer, source: str, projection: str, scale: float) -> np.ndarray:
    params = {"mode": "threshold", "projection": projection, "scale": scale}
    params |= {"ink_color": "#000000", "paper_color": "#ffffff"}
    preset = ortho_sphere(params, 128, (0.0, 0.6, 0.8), "hatching", mesh={"source": source})
    return renderer.render(preset).pixels.astype(np.int32)


def test_the_drawn_strokes_follow_the_files_uvs(renderer, tmp_path):
    """On the flat grid the dominant plane's coordinates are (x, y). With UVs (x, y) the "uv"
    projection draws the same pixels; with UVs (2x, 2y) the pixels of twice the scale; a file
    without UVs falls back to the dominant plane."""
    meshes = tmp_path / "meshes"
    meshes.mkdir(exist_ok=True)
    (meshes / "same.glb").write_bytes(glb(GRID, GRID_FACES, GRID[:, :2]))
    (meshes / "double.glb").write_bytes(glb(GRID, GRID_FACES, 2 * GRID[:, :2]))
    (meshes / "none.glb").write_bytes(glb(GRID, GRID_FACES, None))
    plane = _hatched(renderer, "file:same.glb", "dominant", 6.0)
    plane2 = _hatched(renderer, "file:same.glb", "dominant", 12.0)
    inked = (plane == 0).all(axis=2).mean()
    assert 0.1 < inked < 0.9  # strokes, not a flat tone
    assert np.abs(plane - plane2).max() > 0  # the scale shows
    np.testing.assert_array_equal(_hatched(renderer, "file:same.glb", "uv", 6.0), plane)
    np.testing.assert_array_equal(_hatched(renderer, "file:double.glb", "uv", 6.0), plane2)
    np.testing.assert_array_equal(_hatched(renderer, "file:none.glb", "uv", 6.0), plane)
