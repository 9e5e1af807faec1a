"""glTF as people publish it: Draco, meshopt and quantized twins of one plain file,
the scene as the file places it, required extensions, missing buffers and other formats.

The files in tests/fixtures/gltf/ are made by real tools (scripts/make-gltf-fixtures.sh: glTF
Transform, Draco, meshoptimizer) from meshes built from numbers, so every expectation here is
computed independently of the reader: the torus's counts from its grid, placements from the
node transforms written out by hand."""

from __future__ import annotations

import io
import json
import struct
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from server.render.meshes import gltf_draco, gltf_meshopt, gltf_reader
from server.render.meshes.edges import edge_table
from server.render.meshes.gltf_reader import read_gltf
from server.render.meshes.loader import (
    MeshError,
    folder_resources,
    read_mesh_file,
    resolve_mesh,
)

FIXTURES = Path(__file__).parent / "fixtures" / "gltf"
# The torus: 32 segments x 16 rings of quads, two primitives of 16 segments each.
SEG, RING = 32, 16
TWINS = (
    "torus-draco.glb",
    "torus-draco-per-primitive.glb",  # quantized on a grid a primitive: the seams stored apart
    "torus-draco-sequential.glb",
    "torus-meshopt.glb",
    "torus-quantized.glb",
    "torus-data-uri.gltf",
)


def read(name: str, resources: bool = False, max_triangles: int = 10**6):
    path = FIXTURES / name
    found = folder_resources(FIXTURES) if resources else None
    return read_mesh_file(path.read_bytes(), path.suffix, path.stem, max_triangles, found)


def glb_with(name: str, edit) -> bytes:
    """A fixture GLB with its JSON changed by ``edit`` (the BIN chunk kept)."""
    data = (FIXTURES / name).read_bytes()
    size = struct.unpack_from("<I", data, 12)[0]
    doc = edit(json.loads(data[20 : 20 + size]))
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + size :]
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


def normalised(points: np.ndarray) -> np.ndarray:
    """Points as the loader normalises a mesh: bounding-box centre, bounding-sphere radius 1."""
    centre = (points.min(axis=0) + points.max(axis=0)) / 2
    return (points - centre) / np.linalg.norm(points - centre, axis=1).max()


def same_points(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    """Two point sets equal within ``tol``, whatever their order."""
    if a.shape != b.shape:
        return False
    order = lambda p: p[np.lexsort(np.round(p / (tol * 10), 0).T[::-1])]  # noqa: E731
    return bool(np.abs(order(a) - order(b)).max() <= tol)


def cube_corners(matrix: np.ndarray) -> np.ndarray:
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    return corners @ matrix[:3, :3].T + matrix[:3, 3]


def affine(translate=(0, 0, 0), scale=(1, 1, 1), rot_z_deg: float = 0.0) -> np.ndarray:
    c, s = np.cos(np.radians(rot_z_deg)), np.sin(np.radians(rot_z_deg))
    m = np.identity(4)
    m[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.diag(scale)
    m[:3, 3] = translate
    return m


def test_the_plain_torus_is_its_grid():
    plain = read("torus-plain.glb")
    mesh = plain.mesh
    assert mesh.triangle_count == 2 * SEG * RING
    assert mesh.vertex_count == SEG * RING  # the seams between the halves welded
    assert mesh.material_names == ("red", "blue")
    counts = edge_table(mesh, 60.0).counts()
    assert counts["edges"] == 3 * SEG * RING  # closed: each edge has two faces
    assert counts["border"] == 0 and counts["nonmanifold"] == 0
    assert counts["material"] == 2 * RING  # the two seams, a ring each
    assert plain.decoded == () and plain.ignored == ()
    lo, hi = plain.bounds
    assert np.allclose(lo, (-1.4, -0.4, -1.4)) and np.allclose(hi, (1.4, 0.4, 1.4))


@pytest.mark.parametrize("name", TWINS)
def test_compressed_twins_have_the_plain_triangles_and_edge_classes(name):
    plain, twin = read("torus-plain.glb").mesh, read(name).mesh
    assert twin.triangle_count == plain.triangle_count
    assert twin.vertex_count == plain.vertex_count
    assert twin.material_names == plain.material_names
    assert edge_table(twin, 60.0).counts() == edge_table(plain, 60.0).counts()
    # The same triangles, whatever order the codec left them in: each twin triangle's nearest
    # plain triangle (by centroid) has the same corners, the same material, and no two share one;
    # within the codecs' quantization (Draco 14 bits, meshopt and quantize 16 or fewer).
    tc, pc = (m.positions[m.faces].astype(np.float64) for m in (twin, plain))
    distance = np.linalg.norm(tc.mean(axis=1)[:, None] - pc.mean(axis=1)[None], axis=2)
    nearest = distance.argmin(axis=1)
    assert len(set(nearest.tolist())) == len(nearest)
    for t, p in zip(tc, pc[nearest], strict=True):
        assert same_points(t, p, 2e-3)
    assert np.array_equal(twin.face_material, plain.face_material[nearest])


def test_seams_close_only_between_draco_primitives_and_within_reach():
    """Two squares side by side, the shared side's copies 1e-5 apart (a quantization step of
    a unit primitive at 14 bits is 6e-5), and a third square's side 0.01 from the second's:
    the first seam closes, the gap stays, and a primitive's own border never closes on itself."""
    square = np.array([[0, 1, 2], [0, 2, 3]])

    def quad(x0, x1):
        return np.array([[x0, 0, 0], [x1, 0, 0], [x1, 1, 0], [x0, 1, 0]], dtype=float)

    positions = [quad(0, 1), quad(1 + 1e-5, 2), quad(2.01, 3)]
    faces = [square, square, square]
    moved = gltf_draco.close_seams(positions, faces, [True, True, True])
    assert moved == 2
    assert np.array_equal(positions[1][[0, 3]], positions[0][[1, 2]])  # the seam, one point each
    assert np.allclose(positions[2], quad(2.01, 3))  # 0.01 away: left as stored
    thin = [np.array([[0, 0, 0], [1, 0, 0], [1, 1e-5, 0]], dtype=float)]
    assert gltf_draco.close_seams(thin, [np.array([[0, 1, 2]])], [True]) == 0
    plain = [quad(0, 1), quad(1 + 1e-5, 2)]
    assert gltf_draco.close_seams(plain, [square, square], [False, False]) == 0


def test_a_dense_seam_closes_point_to_point_and_keeps_its_points():
    """Two strips sharing a seam of 5,000 points 2e-4 apart (less than the reach, 1/4096 of
    the strips' size), one strip's copies 1e-6 off: each copy lands on its own twin, and the
    seam keeps its 5,000 points (it was closed as a chain: all of them became one point)."""
    n = 5000
    x = np.linspace(0.0, 1.0, n)

    def strip(side: float, off: float) -> np.ndarray:
        seam = np.stack([x, np.full(n, off), np.zeros(n)], axis=1)
        return np.concatenate([seam, seam + (0.0, side, 0.0)])

    k = np.arange(n - 1)
    faces = np.concatenate([np.stack([k, k + 1, n + k], 1), np.stack([k + 1, n + k + 1, n + k], 1)])
    below, above = strip(-0.5, 0.0), strip(0.5, 1e-6)
    positions = [below.copy(), above.copy()]
    assert gltf_draco.close_seams(positions, [faces, faces], [True, True]) == n
    assert np.array_equal(positions[1][:n], below[:n])  # each copy on its twin
    assert np.array_equal(positions[0], below) and np.array_equal(positions[1][n:], above[n:])


def test_what_was_decoded_is_named():
    assert read("torus-draco.glb").decoded == ("KHR_draco_mesh_compression",)
    assert read("torus-meshopt.glb").decoded == ("EXT_meshopt_compression", "KHR_mesh_quantization")
    assert read("torus-quantized.glb").decoded == ("KHR_mesh_quantization",)
    coated = read("cube-clearcoat-used.glb")
    assert coated.ignored == ("KHR_materials_clearcoat",) and coated.decoded == ()
    assert coated.mesh.triangle_count == 12 and coated.mesh.material_names == ("coated",)


def test_nested_nodes_trs_and_matrix_place_each_cube():
    """group (T 10,0,0; S 2) > turned (T 0,3,0; R 90° about z; S 1,3,1), moved (a matrix:
    T 0,0,-4; S 1,1,3); alone at the origin. Expected corners written from the transforms."""
    group = affine((10, 0, 0), (2, 2, 2))
    turned = group @ affine((0, 3, 0), (1, 3, 1), 90.0)
    moved = group @ affine((0, 0, -4), (1, 1, 3))
    expected = np.concatenate([cube_corners(turned), cube_corners(moved), cube_corners(np.eye(4))])
    got = read("nested-nodes.gltf")
    assert got.mesh.triangle_count == 36 and got.mesh.vertex_count == 24
    assert np.allclose(got.bounds[0], expected.min(axis=0))
    assert np.allclose(got.bounds[1], expected.max(axis=0))
    assert np.allclose(got.bounds[1], (13, 7, 1))  # the turned box: 6 along x
    assert same_points(got.mesh.positions.astype(float), normalised(expected), 1e-5)


def test_morph_targets_and_skins_at_rest_pose():
    """The morphed cube moved by its default weight 0.5 of (0, 0, 1); the skinned cube at its
    joint (0, 5, 0), its own node's (100, 0, 0) not counting."""
    morphed = cube_corners(affine((0, 0, 0.5)))
    skinned = cube_corners(affine((0, 5, 0)))
    got = read("morph-skin-rest.glb")
    assert got.mesh.triangle_count == 24
    assert same_points(
        got.mesh.positions.astype(float), normalised(np.concatenate([morphed, skinned])), 1e-5
    )


def test_a_joint_outside_the_scene_is_placed_by_its_parents():
    """The joint moved under a node (0, 1, 0) that the scene does not list: at (0, 6, 0)."""

    def edit(d):
        d["nodes"].append({"name": "rig", "translation": [0, 1, 0], "children": [0]})
        d["scenes"] = [{"nodes": [2, 1]}]
        return d

    got = read_mesh_file(glb_with("morph-skin-rest.glb", edit), "glb", "x", 1000)
    morphed = cube_corners(affine((0, 0, 0.5)))
    skinned = cube_corners(affine((0, 6, 0)))
    assert same_points(
        got.mesh.positions.astype(float), normalised(np.concatenate([morphed, skinned])), 1e-5
    )


def test_joints_outside_the_scene_share_their_parents_transforms(monkeypatch):
    """Sixty joints in a chain outside the scene, joint 0 at its end: each node's transform is
    made once (they were made again for every joint below them, so that a file of many such
    joints took minutes), and the cube is placed by all of them."""

    def edit(d):
        chain = list(range(len(d["nodes"]), len(d["nodes"]) + 60))
        for below in [*chain[1:], 0]:
            d["nodes"].append({"translation": [0, 0.1, 0], "children": [below]})
        d["scenes"] = [{"nodes": [2, 1]}]
        d["skins"][0]["joints"] += chain
        del d["skins"][0]["inverseBindMatrices"]  # the file's one is the identity
        return d

    data = glb_with("morph-skin-rest.glb", edit)
    made = []
    real = gltf_reader.trs_matrix
    monkeypatch.setattr(gltf_reader, "trs_matrix", lambda node: made.append(1) or real(node))
    got = read_mesh_file(data, "glb", "x", 1000)
    assert len(made) == 63  # the scene's two nodes, the chain's sixty and joint 0
    morphed = cube_corners(affine((0, 0, 0.5)))
    skinned = cube_corners(affine((0, 11, 0)))
    assert same_points(
        got.mesh.positions.astype(float), normalised(np.concatenate([morphed, skinned])), 1e-5
    )


def skinned_glb(count: int) -> tuple[bytes, np.ndarray]:
    """A GLB of ``count`` random vertices (as triangles in threes), each wholly bound to one
    joint at (0, 5, 0), and those vertices as placed by the joint."""
    pos = np.random.default_rng(0).random((count, 3)).astype(np.float32)
    blobs = [
        pos.tobytes(),
        np.zeros((count, 4), np.uint8).tobytes(),  # JOINTS_0: joint 0
        np.tile(np.array([1, 0, 0, 0], np.float32), (count, 1)).tobytes(),  # WEIGHTS_0
    ]
    starts = np.cumsum([0] + [len(b) for b in blobs])
    views = [
        {"buffer": 0, "byteOffset": int(at), "byteLength": len(b)}
        for at, b in zip(starts, blobs, strict=False)
    ]
    kinds = [(5126, "VEC3"), (5121, "VEC4"), (5126, "VEC4")]
    attributes = {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": int(starts[-1])}],
        "bufferViews": views,
        "accessors": [
            {"bufferView": i, "componentType": c, "type": t, "count": count}
            for i, (c, t) in enumerate(kinds)
        ],
        "meshes": [{"primitives": [{"attributes": attributes}]}],
        "nodes": [{"mesh": 0, "skin": 0}, {"translation": [0, 5, 0]}],
        "skins": [{"joints": [1]}],
        "scenes": [{"nodes": [0, 1]}],
    }
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    binary = b"".join(blobs)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    body += struct.pack("<II", len(binary), 0x004E4942) + binary
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body, pos + (0.0, 5.0, 0.0)


def test_skinning_does_not_hold_a_matrix_per_influence_of_every_vertex():
    """120 k skinned vertices (a 3.8 MB file) read in less memory at the peak than a 4x4 matrix
    for each of every vertex's four influences would take alone, 512 bytes a vertex (the read
    held them all at once: 100 MB at its peak, 42 MB now)."""
    count = 120_000
    data, placed = skinned_glb(count)
    tracemalloc.start()
    try:
        parts = read_gltf(data, "glb", 10**6)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert np.allclose(parts.positions[0], placed)
    assert peak < 512 * count, peak


def test_a_node_with_two_parents_is_refused():
    """A node listed twice (under two parents, or twice in a scene) would place its subtree
    twice, and a chain of them doubles at each level: refused, as glTF allows one parent."""

    def edit(d):
        d["nodes"] += [{"children": [2]}, {"children": [2]}]
        d["scenes"] = [{"nodes": [3, 4]}]
        return d

    with pytest.raises(MeshError, match="node 2 has two parents"):
        read_mesh_file(glb_with("morph-skin-rest.glb", edit), "glb", "x", 1000)


def test_z_up_turns_upright(tmp_path):
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    (meshes / "pyramid.glb").write_bytes((FIXTURES / "pyramid-z-up.glb").read_bytes())
    as_is = resolve_mesh("file:pyramid.glb", None, meshes, tmp_path, 1000)
    upright = resolve_mesh("file:pyramid.glb", None, meshes, tmp_path, 1000, up="z")
    # The apex (0, 0, 3) is the highest point along z as stored, along y once upright.
    apex = np.argmax(as_is.positions[:, 2])
    assert np.allclose(as_is.positions[apex, :2], 0, atol=1e-6)
    top = np.argmax(upright.positions[:, 1])
    assert np.allclose(upright.positions[top, [0, 2]], 0, atol=1e-6)
    assert np.allclose(upright.positions[:, 1], as_is.positions[:, 2])

    # A rotation: the faces still wind outward (positive signed volume).
    def volume(m):
        p = m.positions[m.faces].astype(np.float64)
        return np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6

    assert volume(as_is) > 0 and np.isclose(volume(upright), volume(as_is))


def test_an_unknown_required_extension_is_refused_by_name():
    with pytest.raises(MeshError) as err:
        read("cube-instancing-required.glb")
    message = str(err.value)
    assert "EXT_mesh_gpu_instancing" in message and "gltf-transform uninstance" in message
    nope = ["EXT_toonlab_nope"]
    made_up = glb_with(
        "torus-plain.glb", lambda d: {**d, "extensionsUsed": nope, "extensionsRequired": nope}
    )
    with pytest.raises(MeshError, match="requires the glTF extension EXT_toonlab_nope"):
        read_mesh_file(made_up, "glb", "x", 10**6)


@pytest.mark.parametrize(
    ("name", "module", "extension"),
    [
        ("torus-draco.glb", gltf_draco, "KHR_draco_mesh_compression"),
        ("torus-meshopt.glb", gltf_meshopt, "EXT_meshopt_compression"),
    ],
)
def test_a_missing_decoder_refuses_its_extension_by_name(monkeypatch, name, module, extension):
    monkeypatch.setattr(module, "available", lambda: False)
    with pytest.raises(MeshError, match=f"requires the glTF extension {extension}"):
        read(name)


def test_an_external_buffer_is_named_when_missing_and_read_beside_a_file():
    with pytest.raises(MeshError) as err:
        read("torus-external.gltf")
    message = str(err.value)
    assert "'torus-external.bin'" in message and "GLB" in message and "data URIs" in message
    beside = read("torus-external.gltf", resources=True).mesh
    plain = read("torus-plain.glb").mesh
    assert np.array_equal(beside.positions, plain.positions)
    assert np.array_equal(beside.faces, plain.faces)


def test_resources_stay_in_their_folder(tmp_path):
    (tmp_path / "secret.bin").write_bytes(b"x")
    (tmp_path / "in").mkdir()
    found = folder_resources(tmp_path / "in")
    assert found("../secret.bin") is None and found("/etc/passwd") is None
    assert found(".hidden") is None and found("missing.bin") is None


@pytest.mark.parametrize(
    ("data", "what"),
    [
        (b"Kaydara FBX Binary  \x00\x1a\x00", "an FBX file"),
        (b"BLENDER-v300RENDH", "a Blender .blend file"),
        (b"PK\x03\x04\x14\x00\x00\x00", "a ZIP archive"),
    ],
)
def test_other_formats_are_named_with_the_formats_that_work(data, what):
    with pytest.raises(MeshError) as err:
        read_mesh_file(data + bytes(64), "glb", "x", 1000)
    message = str(err.value)
    assert message.startswith(f"this is {what}, not a GLB file")
    assert "obj, ply, stl, glb, gltf" in message and "export the model as GLB" in message


def test_a_glb_saved_as_gltf_still_reads():
    data = (FIXTURES / "torus-plain.glb").read_bytes()
    assert read_mesh_file(data, "gltf", "x", 10**6).mesh.triangle_count == 2 * SEG * RING


def position_stride(stride: int):
    """An edit giving the bufferView of the first primitive's POSITION this byteStride."""

    def edit(d):
        position = d["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        d["bufferViews"][d["accessors"][position]["bufferView"]]["byteStride"] = stride
        return d

    return edit


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda d: {**d, "nodes": [{**d["nodes"][0], "children": [0]}]}, "its own ancestor"),
        (
            lambda d: {**d, "accessors": [{**a, "count": 10**7} for a in d["accessors"]]},
            "reads past its bufferView",
        ),
        (lambda d: {**d, "asset": {"version": "1.0"}}, "glTF version '1.0'"),
        (lambda d: {**d, "meshes": [{"primitives": [{"attributes": {}}]}]}, "has no POSITION"),
        (lambda d: {**d, "nodes": [{"mesh": "zero"}]}, "names meshes 'zero'"),
        (lambda d: {**d, "extensionsRequired": "KHR_draco"}, "must be a list of names"),
        # Elements overlapping each other: read, they were values made of two vertices.
        (position_stride(4), r"byteStride 4 is less than accessor \d+'s element \(12 bytes\)"),
        (position_stride(-12), r"byteStride -12 is less than accessor \d+'s element"),
    ],
)
def test_broken_files_say_what_is_wrong(edit, match):
    with pytest.raises(MeshError, match=match):
        read_mesh_file(glb_with("torus-plain.glb", edit), "glb", "x", 10**6)


def test_json_nested_past_the_parser_is_named_without_its_error_text():
    deep = b'{"asset": {"version": "2.0"}, "x": ' + b"[" * 100_000 + b"]" * 100_000 + b"}"
    with pytest.raises(MeshError) as caught:
        read_mesh_file(deep, "gltf", "x", 10**6)
    assert str(caught.value) == "not a valid GLTF file: its JSON nests too deeply"


def test_chunks_past_the_bin_chunk_are_not_read():
    """glTF: a reader ignores chunks after JSON and BIN. Read, 4 M empty ones took 8 s and
    450 MB (32 MB of file); a damaged one there (its length past the end) is not read either."""
    plain = (FIXTURES / "torus-plain.glb").read_bytes()
    tail = struct.pack("<II", 0, 0x12345678) * 1000 + struct.pack("<II", 1 << 30, 0x12345678)
    data = plain[:8] + struct.pack("<I", len(plain) + len(tail)) + plain[12:] + tail
    assert read_mesh_file(data, "glb", "x", 10**6).mesh.triangle_count == 2 * SEG * RING


def test_a_huge_meshopt_count_is_refused_before_decoding():
    def edit(d):
        for view in d["bufferViews"]:
            ext = view.get("extensions", {}).get("EXT_meshopt_compression")
            if ext and ext["mode"] == "ATTRIBUTES":
                ext["count"] = 10**9
        return d

    with pytest.raises(MeshError, match="more than .* bytes"):
        read_mesh_file(glb_with("torus-meshopt.glb", edit), "glb", "x", 10**6)


def test_a_huge_accessor_without_data_is_refused_before_allocating():
    def edit(d):
        d["accessors"][0] = {"componentType": 5126, "type": "VEC3", "count": 10**11}
        return d

    with pytest.raises(MeshError, match="accessor 0 holds 100000000000 values, too many"):
        read_mesh_file(glb_with("torus-plain.glb", edit), "glb", "x", 10**6)


def test_what_a_file_decodes_to_is_limited_in_all(monkeypatch):
    """The limit on decoded data holds for the whole file, not each accessor or view alone:
    primitives sharing one big accessor without data (zeros, nothing in the file) read it
    once each, and before this a few of them took gigabytes."""
    monkeypatch.setattr(gltf_meshopt, "MAX_DECODED_BYTES", 1 << 20)

    def edit(d):
        d["accessors"].append({"componentType": 5126, "type": "VEC3", "count": 40_000})
        first = d["meshes"][0]["primitives"][0]
        shared = {**first, "attributes": {"POSITION": len(d["accessors"]) - 1}}
        d["meshes"][0]["primitives"] = [shared] * 3  # 960 kB read as float64, three times
        return d

    with pytest.raises(MeshError, match=r"past 1048576 bytes decoded, the limit"):
        read_mesh_file(glb_with("torus-plain.glb", edit), "glb", "x", 10**6)
    # The meshopt twin decodes its views to 7,424 bytes and reads 37,632 bytes of values as
    # float64 (its shared indices twice), each view and accessor at most 12,288 bytes.
    monkeypatch.setattr(gltf_meshopt, "MAX_DECODED_BYTES", 40_000)
    with pytest.raises(MeshError, match=r"past 40000 bytes decoded, the limit"):
        read("torus-meshopt.glb")
    monkeypatch.setattr(gltf_meshopt, "MAX_DECODED_BYTES", 7_424 + 37_632)
    assert read("torus-meshopt.glb").mesh.triangle_count == 2 * SEG * RING


def test_a_skins_joint_list_counts_against_the_limit(monkeypatch):
    """A joint is a 4x4 matrix of float64 twice over (its world, and that times its inverse
    bind matrix): 100,000 joints naming one node (a 700 kB list) would be 25.6 MB, past a
    limit of 1 MiB; and 5 M of them, 1.3 GB from a 10 MB file."""
    monkeypatch.setattr(gltf_meshopt, "MAX_DECODED_BYTES", 1 << 20)

    def edit(d):
        d["skins"][0]["joints"] = [0] * 100_000
        del d["skins"][0]["inverseBindMatrices"]
        return d

    with pytest.raises(MeshError, match=r"skin 0's joints would take the file past 1048576 bytes"):
        read_mesh_file(glb_with("morph-skin-rest.glb", edit), "glb", "x", 1000)


def test_the_triangle_limit_holds_for_gltf():
    with pytest.raises(MeshError, match="more than 1000 triangles"):
        read("torus-draco.glb", max_triangles=1000)


PUBLISHED = Path(__file__).parent / "fixtures" / "gltf-published"


def test_suzanne_as_published_on_npm_reads_as_trimesh_and_draco_read_it():
    """The published Draco Suzanne against an independent reader: trimesh's own glTF
    loader with its Draco handler (DracoPy), welded the same way."""
    import trimesh

    from server.render.meshes.geometry import weld
    from server.render.meshes.mesh import make_mesh

    data = (PUBLISHED / "suzanne-draco.glb").read_bytes()
    ours = read_mesh_file(data, "glb", "suzanne", 10**6)
    assert ours.decoded == ("KHR_draco_mesh_compression",)
    parts = trimesh.load(io.BytesIO(data), file_type="glb", force="scene", process=False).dump()
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts[:-1]])
    theirs = weld(
        make_mesh(
            np.concatenate([p.vertices for p in parts]),
            np.concatenate([p.faces + o for p, o in zip(parts, offsets, strict=True)]),
        )
    )
    assert ours.mesh.triangle_count == theirs.triangle_count == 3936
    assert ours.mesh.vertex_count == theirs.vertex_count
    assert edge_table(ours.mesh, 60.0).counts() == edge_table(theirs, 60.0).counts()


def test_suzanne_without_a_draco_decoder_is_refused_by_name(monkeypatch):
    """Not "only degenerate triangles" (the accessors' zeros, read as if the required
    extension were not there), but a refusal naming the missing decoder."""
    monkeypatch.setattr(gltf_draco, "available", lambda: False)
    data = (PUBLISHED / "suzanne-draco.glb").read_bytes()
    with pytest.raises(MeshError, match="requires the glTF extension KHR_draco_mesh_compression"):
        read_mesh_file(data, "glb", "suzanne", 10**6)
