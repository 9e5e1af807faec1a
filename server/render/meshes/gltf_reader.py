"""glTF 2.0 (.gltf and .glb) read as the file places it, extensions first.

Before any geometry the file's ``extensionsRequired`` are checked: glTF 2.0 says a loader must
refuse a required extension it does not support, so every one but those decoded here is a
refusal naming it (and, where there is one, the way to re-export without it). Decoded:
``KHR_draco_mesh_compression`` (gltf_draco.py), ``EXT_meshopt_compression`` (gltf_meshopt.py) and
``KHR_mesh_quantization`` (integer attributes, read through their accessors). An extension
only used, not required, is ignored and listed as such.

The scene is the file's default scene (or every root node when it has none), each node's
transform (TRS or matrix) applied down its hierarchy; every mesh, every triangle primitive
(strips and fans as triangles; points and lines are skipped). Morph targets are at the node's
(or mesh's) default weights, skins at the pose the file's joint nodes give (``joint world x
inverse bind``, blended by JOINTS_0/WEIGHTS_0; the skinned node's own transform does not count,
as the specification says). Each glTF material is a material id, named by its ``name``
(``materialN`` without one; ``default`` for primitives without a material).
Images, textures, cameras, lights and animations are not read.
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import unquote

import numpy as np

from . import gltf_draco, gltf_meshopt
from .mesh import MeshError

QUANTIZATION = "KHR_mesh_quantization"
DECODED = (gltf_draco.EXTENSION, gltf_meshopt.EXTENSION, QUANTIZATION)
# Required extensions refused with a way out beyond re-exporting without them.
REFUSAL_HINTS = {
    "EXT_mesh_gpu_instancing": "it places copies of meshes that toonlab would not draw; "
    "`gltf-transform uninstance in.glb out.glb` writes them as plain nodes",
    "KHR_meshopt_compression": "`gltf-transform copy in.glb out.glb` writes it uncompressed",
    "KHR_texture_basisu": "toonlab does not read textures; re-export without KTX2 textures",
}
COMPONENTS: dict[int, Any] = {
    5120: np.int8,
    5121: np.uint8,
    5122: np.int16,
    5123: np.uint16,
    5125: np.uint32,
    5126: np.float32,
}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
GLB_MAGIC, JSON_CHUNK, BIN_CHUNK = b"glTF", 0x4E4F534A, 0x004E4942
MAX_DEPTH = 64  # node nesting: deeper is a loop or a hostile file
SKIN_RUN = 16384  # vertices skinned at once (8 MiB of joint matrices)

Resources = Callable[[str], bytes | None]


@dataclass
class GltfParts:
    """What a glTF file holds, placed: triangles by material, and what was read of it."""

    positions: list[np.ndarray] = field(default_factory=list)  # (V, 3) float64 per primitive
    faces: list[np.ndarray] = field(default_factory=list)  # (F, 3) int64, local to each
    materials: list[int] = field(default_factory=list)  # index into material_names, each
    material_names: list[str] = field(default_factory=list)
    draco: list[bool] = field(default_factory=list)  # each primitive: decoded from Draco
    uvs: list[np.ndarray | None] = field(default_factory=list)  # (V, 2) TEXCOORD_0, or None
    decoded: list[str] = field(default_factory=list)
    ignored: list[str] = field(default_factory=list)

    @property
    def triangle_count(self) -> int:
        return sum(len(f) for f in self.faces)


def read_gltf(
    data: bytes, suffix: str, max_triangles: int, resources: Resources | None = None
) -> GltfParts:
    """Read a .glb or .gltf file's bytes. ``resources`` answers an external URI with its bytes
    (a file beside it in the meshes folder) or None; uploads have none."""
    invalid = f"not a valid {suffix.upper()} file"
    doc, binary = split_glb(data, invalid) if suffix == "glb" else (parse_json(data, invalid), None)
    return _Reader(doc, binary, resources, invalid, max_triangles).read()


def split_glb(data: bytes, invalid: str) -> tuple[dict[str, Any], bytes | None]:
    """A GLB container's JSON and its BIN chunk."""
    if data[:4] != GLB_MAGIC:
        if data.lstrip()[:1] == b"{":
            raise MeshError(f"{invalid}: it is glTF JSON text; upload it as .gltf")
        raise MeshError(f"{invalid}: it does not start with the GLB magic 'glTF'")
    if len(data) < 20:
        raise MeshError(f"{invalid}: it ends inside its header")
    version, _length = struct.unpack_from("<II", data, 4)
    if version != 2:
        raise MeshError(f"{invalid}: it is GLB version {version}; toonlab reads glTF 2.0")
    chunks: list[tuple[int, bytes]] = []
    at = 12
    while at + 8 <= len(data) and len(chunks) < 2:  # JSON, then BIN; a reader ignores the rest
        size, kind = struct.unpack_from("<II", data, at)
        if at + 8 + size > len(data):
            raise MeshError(f"{invalid}: a chunk runs past the end of the file")
        chunks.append((kind, data[at + 8 : at + 8 + size]))
        at += 8 + size
    if not chunks or chunks[0][0] != JSON_CHUNK:
        raise MeshError(f"{invalid}: its first chunk is not JSON")
    binary = chunks[1][1] if len(chunks) > 1 and chunks[1][0] == BIN_CHUNK else None
    return parse_json(chunks[0][1], invalid), binary


def parse_json(data: bytes, invalid: str) -> dict[str, Any]:
    """The glTF JSON object, checked to be glTF 2.0."""
    try:
        doc = json.loads(data.decode("utf-8-sig").rstrip("\0 "))
    except UnicodeDecodeError:
        raise MeshError(f"{invalid}: its JSON is not UTF-8 text") from None
    except RecursionError:  # Python's own words here would name its parser's internals
        raise MeshError(f"{invalid}: its JSON nests too deeply") from None
    except json.JSONDecodeError as exc:
        raise MeshError(f"{invalid}: its JSON does not parse ({exc})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("asset"), dict):
        raise MeshError(f"{invalid}: it has no glTF 'asset' object")
    version = str(doc["asset"].get("version", ""))
    if not version.startswith("2."):
        raise MeshError(f"{invalid}: it is glTF version {version!r}; toonlab reads glTF 2.0")
    return doc


def _names(doc: dict[str, Any], key: str, invalid: str) -> list[str]:
    value = doc.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise MeshError(f"{invalid}: '{key}' must be a list of names")
    return value


def refusal(name: str) -> str:
    """Why a required extension is refused, and what to do."""
    hint = REFUSAL_HINTS.get(name, "re-export the model without it")
    return (
        f"the file requires the glTF extension {name}, which toonlab does not support "
        f"(it reads {', '.join(DECODED)}): {hint}"
    )


def trs_matrix(node: dict[str, Any]) -> np.ndarray:
    """A node's local transform, 4x4, from its column-major matrix or translation x rotation x
    scale (rotation a unit quaternion x, y, z, w)."""
    if "matrix" in node:
        return np.asarray(node["matrix"], dtype=np.float64).reshape(4, 4).T
    tx, ty, tz = node.get("translation", (0.0, 0.0, 0.0))
    x, y, z, w = node.get("rotation", (0.0, 0.0, 0.0, 1.0))
    sx, sy, sz = node.get("scale", (1.0, 1.0, 1.0))
    rot = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    m = np.identity(4)
    m[:3, :3] = rot * np.array([sx, sy, sz])
    m[:3, 3] = (tx, ty, tz)
    return m


def triangles(indices: np.ndarray, mode: int) -> np.ndarray:
    """(F, 3) triangles of a TRIANGLES (4), TRIANGLE_STRIP (5) or TRIANGLE_FAN (6) index list."""
    if mode == 4:
        return indices[: len(indices) // 3 * 3].reshape(-1, 3)
    n = len(indices) - 2
    if n <= 0:
        return np.empty((0, 3), dtype=np.int64)
    k = np.arange(n)
    if mode == 5:  # every other triangle swaps its first two to keep the winding
        even = k % 2 == 0
        a = np.where(even, indices[k], indices[k + 1])
        b = np.where(even, indices[k + 1], indices[k])
        return np.stack([a, b, indices[k + 2]], axis=1)
    return np.stack([np.full(n, indices[0]), indices[k + 1], indices[k + 2]], axis=1)


class _Reader:
    def __init__(
        self,
        doc: dict[str, Any],
        binary: bytes | None,
        resources: Resources | None,
        invalid: str,
        max_triangles: int,
    ) -> None:
        self.doc, self.binary, self.resources = doc, binary, resources
        self.invalid, self.max_triangles = invalid, max_triangles
        self.buffers: dict[int, bytes] = {}
        self.views: dict[int, bytes] = {}
        self.parts = GltfParts()
        self.material_ids: dict[int | None, int] = {}
        self.world: dict[int, np.ndarray] = {}
        self.skinned: list[tuple[int, dict[str, Any]]] = []
        self.decoded_bytes = 0  # what reading has made so far (charge)
        self.parents: dict[int, int] | None = None  # each node's parent, made when a joint needs
        self.unplaced: dict[int, np.ndarray] = {}  # world transforms of nodes outside the scene

    # -- the file's lists ------------------------------------------------------------------
    def item(self, key: str, index: Any, where: str) -> dict[str, Any]:
        items = self.doc.get(key)
        if (
            not isinstance(index, int)
            or isinstance(index, bool)
            or not isinstance(items, list)
            or not 0 <= index < len(items)
            or not isinstance(items[index], dict)
        ):
            raise MeshError(f"{self.invalid}: {where} names {key} {index!r}, which it lacks")
        return items[index]

    def read(self) -> GltfParts:
        used = _names(self.doc, "extensionsUsed", self.invalid)
        required = _names(self.doc, "extensionsRequired", self.invalid)
        decoders = {
            gltf_draco.EXTENSION: gltf_draco.available,
            gltf_meshopt.EXTENSION: gltf_meshopt.available,
        }
        for name in required:
            if name not in DECODED or not decoders.get(name, lambda: True)():
                raise MeshError(refusal(name))
        for name in dict.fromkeys(used + required):
            (self.parts.decoded if name in DECODED else self.parts.ignored).append(name)
        try:
            self.place_scene()
        except MeshError:
            raise
        except (TypeError, ValueError, KeyError, IndexError, AttributeError, OverflowError):
            # A field of the wrong kind somewhere (a string for a number, a short list, JSON's
            # 1e999, which reads as infinity, for an offset or a count).
            raise MeshError(f"{self.invalid}: a field has the wrong type or shape") from None
        return self.parts

    # -- bytes -----------------------------------------------------------------------------
    def charge(self, size: int, what: str) -> None:
        """Count ``size`` bytes that ``what`` makes (a decoded view, an accessor's values as
        float64) against the limit for the whole file: primitives sharing a big accessor read
        it once each, and few compressed bytes decode to many."""
        limit = gltf_meshopt.MAX_DECODED_BYTES
        if self.decoded_bytes + size > limit:
            raise MeshError(
                f"{self.invalid}: {what} would take the file past {limit} bytes decoded, the limit"
            )
        self.decoded_bytes += size

    def buffer(self, index: int) -> bytes:
        if index in self.buffers:
            return self.buffers[index]
        buf = self.item("buffers", index, "a bufferView")
        uri = buf.get("uri")
        if uri is None:
            if index != 0 or self.binary is None:
                raise MeshError(f"{self.invalid}: buffer {index} has no data (no uri, no GLB BIN)")
            data = self.binary
        elif not isinstance(uri, str):
            raise MeshError(f"{self.invalid}: buffer {index}'s uri is not text")
        elif uri.startswith("data:"):
            head, _, payload = uri.partition(",")
            if not head.endswith(";base64"):
                raise MeshError(f"{self.invalid}: buffer {index}'s data URI is not base64")
            try:
                data = base64.b64decode(payload, validate=True)
            except (binascii.Error, ValueError):
                data = None
            if data is None:
                raise MeshError(f"{self.invalid}: buffer {index}'s data URI is not base64")
        else:
            name = unquote(uri)
            found = self.resources(name) if self.resources else None
            if found is None:
                raise MeshError(
                    f"the glTF file's buffer {index} is the external file {name!r}, which toonlab "
                    "does not have: upload a GLB (one file, its buffers inside) or a .gltf with "
                    "its buffers as data URIs, e.g. `gltf-transform copy model.gltf model.glb`"
                )
            data = found
        length = buf.get("byteLength", len(data))
        if not isinstance(length, int) or len(data) < length:
            raise MeshError(f"{self.invalid}: buffer {index} is shorter than its byteLength")
        self.buffers[index] = data
        return data

    def view(self, index: int) -> bytes:
        if index in self.views:
            return self.views[index]
        view = self.item("bufferViews", index, "an accessor")
        ext = (view.get("extensions") or {}).get(gltf_meshopt.EXTENSION)
        if ext is not None and gltf_meshopt.available():
            source = self.slice(self.buffer(ext["buffer"]), ext, f"bufferView {index}'s source")
            where = f"{self.invalid}: bufferView {index}"
            limit = gltf_meshopt.MAX_DECODED_BYTES - self.decoded_bytes
            data = gltf_meshopt.decode_view(ext, source, where, limit)
            self.charge(len(data), f"bufferView {index}")
        else:
            data = self.slice(self.buffer(view["buffer"]), view, f"bufferView {index}")
        self.views[index] = data
        return data

    def slice(self, data: bytes, spec: dict[str, Any], where: str) -> bytes:
        start, length = int(spec.get("byteOffset", 0)), int(spec["byteLength"])
        if start < 0 or length < 0 or start + length > len(data):
            raise MeshError(f"{self.invalid}: {where} runs past the end of its buffer")
        return data[start : start + length]

    def accessor(self, index: int, where: str) -> np.ndarray:
        """An accessor's values as (count, width) float64, normalized integers as 0..1 or
        -1..1 (KHR_mesh_quantization's attributes are read this way), sparse values applied."""
        acc = self.item("accessors", index, where)
        ctype, kind, count = acc["componentType"], acc["type"], int(acc["count"])
        if ctype not in COMPONENTS or kind not in WIDTHS or count < 0:
            raise MeshError(f"{self.invalid}: accessor {index} has an unknown type")
        dtype, width = np.dtype(COMPONENTS[ctype]), WIDTHS[kind]
        if count * width * 8 > gltf_meshopt.MAX_DECODED_BYTES:  # read as float64
            raise MeshError(f"{self.invalid}: accessor {index} holds {count} values, too many")
        self.charge(count * width * 8, f"accessor {index}")
        if "bufferView" in acc:
            values = self.strided(acc, dtype, width, count, index)
        else:
            values = np.zeros((count, width), dtype=dtype)
        if "sparse" in acc:
            values = values.copy()
            sp = acc["sparse"]
            n = int(sp["count"])
            idx_dtype = np.dtype(COMPONENTS[sp["indices"]["componentType"]])
            at = self.packed(sp["indices"], idx_dtype, n, f"accessor {index}'s sparse indices")
            vals = self.packed(sp["values"], dtype, n * width, f"accessor {index}'s sparse values")
            at = at.astype(np.int64)
            if n and (at.min() < 0 or at.max() >= count):
                raise MeshError(f"{self.invalid}: accessor {index}'s sparse indices are past it")
            values[at] = vals.reshape(n, width)
        out = values.astype(np.float64)
        if acc.get("normalized") and dtype.kind in "iu":
            top = float(np.iinfo(dtype).max)
            out = np.maximum(out / top, -1.0)
        return out

    def strided(self, acc: dict[str, Any], dtype: np.dtype, width: int, count: int, index: int):
        view_index = acc["bufferView"]
        data = self.view(view_index)
        stride = self.item("bufferViews", view_index, f"accessor {index}").get("byteStride")
        element = dtype.itemsize * width
        stride = int(stride or element)
        if stride < element:  # elements overlapping (glTF: at least the element, 4 to 252)
            raise MeshError(
                f"{self.invalid}: bufferView {view_index}'s byteStride {stride} is less than "
                f"accessor {index}'s element ({element} bytes)"
            )
        start = int(acc.get("byteOffset", 0))
        if count and (start < 0 or start + stride * (count - 1) + element > len(data)):
            raise MeshError(f"{self.invalid}: accessor {index} reads past its bufferView")
        if not count:
            return np.zeros((0, width), dtype=dtype)
        return np.ndarray((count, width), dtype, data, start, (stride, dtype.itemsize))

    def packed(self, spec: dict[str, Any], dtype: np.dtype, n: int, where: str) -> np.ndarray:
        data = self.view(spec["bufferView"])
        start = int(spec.get("byteOffset", 0))
        if start < 0 or start + n * dtype.itemsize > len(data):
            raise MeshError(f"{self.invalid}: {where} read past their bufferView")
        return np.frombuffer(data, dtype, n, start)

    # -- the scene ---------------------------------------------------------------------------
    def place_scene(self) -> None:
        nodes = self.doc.get("nodes", [])
        scenes = self.doc.get("scenes")
        if scenes:
            scene = self.item("scenes", self.doc.get("scene", 0), "the file's 'scene'")
            roots = list(scene.get("nodes", []))
        else:  # no scenes: every node that is nobody's child
            children = {c for n in nodes if isinstance(n, dict) for c in n.get("children", [])}
            roots = [i for i in range(len(nodes)) if i not in children]
        self.walk(roots, np.identity(4), ())
        # Skinned meshes at the pose their joints' nodes give, which needs every node's world.
        for node_index, node in self.skinned:
            self.skinned_mesh(node_index, node)
        if not self.parts.faces:
            raise MeshError(f"{self.invalid}: its scene holds no triangles")
        gltf_draco.close_seams(self.parts.positions, self.parts.faces, self.parts.draco)

    def walk(self, indices: list[Any], parent: np.ndarray, path: tuple[int, ...]) -> None:
        if len(path) > MAX_DEPTH:
            raise MeshError(f"{self.invalid}: its nodes nest deeper than {MAX_DEPTH}")
        for index in indices:
            node = self.item("nodes", index, "a scene or node")
            if index in path:
                raise MeshError(f"{self.invalid}: node {index} is its own ancestor")
            if index in self.world:  # also what keeps a shared subtree from growing exponentially
                raise MeshError(f"{self.invalid}: node {index} has two parents (glTF allows one)")
            world = parent @ trs_matrix(node)
            self.world[index] = world
            if "mesh" in node:
                if "skin" in node:
                    self.skinned.append((index, node))
                else:
                    self.add_mesh(node, world, None)
            self.walk(list(node.get("children", [])), world, (*path, index))

    def skinned_mesh(self, index: int, node: dict[str, Any]) -> None:
        skin = self.item("skins", node["skin"], f"node {index}")
        joints = list(skin.get("joints", []))
        self.charge(len(joints) * 2 * 128, f"skin {node['skin']}'s joints")  # two 4x4 a joint
        worlds = [self.node_world(j, f"skin {node['skin']}") for j in joints]
        if "inverseBindMatrices" in skin:
            ibm = self.accessor(skin["inverseBindMatrices"], f"skin {node['skin']}")
            ibm = ibm.reshape(-1, 4, 4).transpose(0, 2, 1)  # column-major
            if len(ibm) < len(joints):
                raise MeshError(f"{self.invalid}: skin {node['skin']} lacks inverse bind matrices")
        else:
            ibm = np.broadcast_to(np.identity(4), (len(joints), 4, 4))
        joint_matrices = np.stack(worlds) @ ibm[: len(joints)] if joints else None
        self.add_mesh(node, np.identity(4), joint_matrices)

    def node_world(self, index: Any, where: str) -> np.ndarray:
        """A node's world transform, placed in the scene or not (a joint may be outside it).
        Each node's transform is made once, however many joints lie below it."""
        for known in (self.world, self.unplaced):
            if index in known:
                return known[index]
        self.item("nodes", index, where)
        if self.parents is None:
            self.parents = {
                c: i
                for i, n in enumerate(self.doc.get("nodes", []))
                if isinstance(n, dict)
                for c in n.get("children", [])
            }
        chain = [index]  # up to the first node whose world is known, or a root
        while chain[-1] in self.parents:
            parent = self.parents[chain[-1]]
            if parent in self.world or parent in self.unplaced:
                break
            if len(chain) > MAX_DEPTH:
                raise MeshError(f"{self.invalid}: its nodes nest deeper than {MAX_DEPTH}")
            chain.append(parent)
        parent = self.parents.get(chain[-1])
        world = np.identity(4) if parent is None else self.node_world(parent, where)
        for i in reversed(chain):
            world = world @ trs_matrix(self.item("nodes", i, where))
            self.unplaced[i] = world
        return world

    def add_mesh(self, node: dict[str, Any], world: np.ndarray, joints: np.ndarray | None) -> None:
        mesh_index = node["mesh"]
        mesh = self.item("meshes", mesh_index, "a node")
        weights = node.get("weights", mesh.get("weights"))
        for k, prim in enumerate(mesh.get("primitives", [])):
            where = f"mesh {mesh_index} primitive {k}"
            mode = prim.get("mode", 4)
            if mode not in (4, 5, 6):
                continue  # points and lines: nothing to shade
            self.parts.draco.append(False)
            pos, faces, extra = self.primitive(prim, where, joints is not None)
            if weights:
                pos = self.morphed(prim, pos, weights, where)
            if joints is not None and extra:
                pos = self.skin(pos, extra, joints, where)
            else:
                pos = pos @ world[:3, :3].T + world[:3, 3]
            if len(faces) and (faces.min() < 0 or faces.max() >= len(pos)):
                raise MeshError(f"{self.invalid}: {where} has an index past its vertices")
            if self.parts.triangle_count + len(faces) > self.max_triangles:
                raise MeshError(f"the mesh has more than {self.max_triangles} triangles, the limit")
            self.parts.positions.append(pos)
            self.parts.faces.append(faces)
            self.parts.uvs.append(self.texcoords(prim, len(pos), where))
            self.parts.materials.append(self.material(prim.get("material")))

    def primitive(
        self, prim: dict[str, Any], where: str, skinned: bool
    ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        attributes = prim.get("attributes") or {}
        if "POSITION" not in attributes:
            raise MeshError(f"{self.invalid}: {where} has no POSITION")
        names = ("POSITION", "JOINTS_0", "WEIGHTS_0") if skinned else ("POSITION",)
        draco = (prim.get("extensions") or {}).get(gltf_draco.EXTENSION)
        if draco is not None and gltf_draco.available():
            stream = self.view(draco["bufferView"])
            faces, values = gltf_draco.decode_primitive(
                draco, stream, names, f"{self.invalid}: {where}"
            )
            for name in values:
                acc = self.item("accessors", attributes.get(name), where)
                ctype = COMPONENTS.get(acc.get("componentType"))
                if acc.get("normalized") and ctype is not None and np.dtype(ctype).kind in "iu":
                    values[name] = values[name] / float(np.iinfo(ctype).max)
            self.parts.draco[-1] = True  # the primitive being read (add_mesh appended it)
            extra = {k: v for k, v in values.items() if k != "POSITION"}
            return values["POSITION"], faces, extra if len(extra) == 2 else {}
        pos = self.accessor(attributes["POSITION"], where)
        if pos.shape[1] != 3:
            raise MeshError(f"{self.invalid}: {where}'s POSITION is not VEC3")
        if "indices" in prim:
            indices = self.accessor(prim["indices"], where)[:, 0].astype(np.int64)
        else:
            indices = np.arange(len(pos), dtype=np.int64)
        faces = triangles(indices, prim.get("mode", 4))
        extra = {}
        if skinned and "JOINTS_0" in attributes and "WEIGHTS_0" in attributes:
            extra = {n: self.accessor(attributes[n], where) for n in ("JOINTS_0", "WEIGHTS_0")}
        return pos, faces, extra

    def texcoords(self, prim: dict[str, Any], count: int, where: str) -> np.ndarray | None:
        """A primitive's TEXCOORD_0 as (V, 2), or None: none, or Draco-compressed (its UVs are
        not decoded; the primitive is then without them)."""
        index = (prim.get("attributes") or {}).get("TEXCOORD_0")
        if index is None or self.parts.draco[-1]:
            return None
        uv = self.accessor(index, f"{where}'s TEXCOORD_0")
        if uv.shape != (count, 2):
            raise MeshError(f"{self.invalid}: {where}'s TEXCOORD_0 is not one VEC2 a vertex")
        if not np.isfinite(uv).all():
            raise MeshError(f"{self.invalid}: {where}'s TEXCOORD_0 is not finite")
        return uv

    def morphed(self, prim: dict[str, Any], pos: np.ndarray, weights: list[Any], where: str):
        for w, target in zip(weights, prim.get("targets", []), strict=False):
            if float(w) and "POSITION" in target:
                delta = self.accessor(target["POSITION"], f"{where}'s morph target")
                if delta.shape != pos.shape:
                    raise MeshError(f"{self.invalid}: {where}'s morph target has another shape")
                pos = pos + float(w) * delta
        return pos

    def skin(self, pos: np.ndarray, extra: dict[str, np.ndarray], joints: np.ndarray, where: str):
        index = extra["JOINTS_0"].astype(np.int64)
        weight = extra["WEIGHTS_0"]
        if index.shape != (len(pos), 4) or weight.shape != (len(pos), 4):
            raise MeshError(f"{self.invalid}: {where}'s JOINTS_0/WEIGHTS_0 do not match POSITION")
        if len(index) and (index.min() < 0 or index.max() >= len(joints)):
            raise MeshError(f"{self.invalid}: {where} names a joint its skin lacks")
        homogeneous = np.concatenate([pos, np.ones((len(pos), 1))], axis=1)
        out = np.empty_like(pos)
        # In runs of SKIN_RUN vertices: a 4x4 matrix for each of a vertex's four influences is
        # 512 bytes a vertex, which all at once would be 20 times the vertices' own size.
        for at in range(0, len(pos), SKIN_RUN):
            run = slice(at, at + SKIN_RUN)
            blended = np.einsum("vk,vkij->vij", weight[run], joints[index[run]])
            out[run] = np.einsum("vij,vj->vi", blended, homogeneous[run])[:, :3]
        return out

    def material(self, index: Any) -> int:
        if index in self.material_ids:
            return self.material_ids[index]
        if index is None:
            label = "default"
        else:
            name = self.item("materials", index, "a primitive").get("name")
            label = name if isinstance(name, str) and name else f"material{index}"
        names = self.parts.material_names
        if label in names:  # two materials of one name stay two ids
            label = f"{label} ({index})"
        names.append(label)
        self.material_ids[index] = len(names) - 1
        return self.material_ids[index]
