"""Resolve a preset's mesh source to MeshData: built-ins, files and uploads.

OBJ, PLY and STL are read with trimesh; glTF and GLB with gltf_reader.py (extensions, the scene
as the file places it). Each material of a file becomes a material id.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .builtin import load_builtin
from .catalog import MESH_SUFFIXES, other_format_message
from .geometry import normalise, weld
from .gltf_reader import Resources, read_gltf
from .mesh import MeshData, MeshError, make_mesh

TEXT_SUFFIXES = ("obj",)  # read by trimesh, text only (PLY and STL have binary forms)

__all__ = [
    "MESH_SUFFIXES",
    "MeshError",
    "MeshFile",
    "parse_mesh_bytes",
    "read_mesh_file",
    "resolve_mesh",
    "upright",
]


# Formats people try that toonlab does not read, by their first bytes: what the file is and
# what to do, instead of a parser's complaint about the format its name claims.
OTHER_FORMATS = (
    (b"Kaydara FBX Binary", "an FBX file"),
    (b"; FBX ", "an FBX file"),
    (b"BLENDER", "a Blender .blend file"),
    (b"PK\x03\x04", "a ZIP archive"),
)


@dataclass(frozen=True)
class MeshFile:
    """A parsed mesh file: the welded, normalised mesh and what was read of the file."""

    mesh: MeshData
    decoded: tuple[str, ...] = ()  # glTF extensions decoded
    ignored: tuple[str, ...] = ()  # glTF extensions used but not required, not read
    bounds: tuple[tuple[float, ...], tuple[float, ...]] = ((0.0,) * 3, (0.0,) * 3)
    # the file's bounding box, min and max, as the file places it, before normalising

    def describe(self) -> dict[str, Any]:
        """What an upload answers about the file (the worker's inspect_mesh reply)."""
        return {
            "triangles": self.mesh.triangle_count,
            "vertices": self.mesh.vertex_count,
            "materials": list(self.mesh.material_names),
            "extensions": {"decoded": list(self.decoded), "ignored": list(self.ignored)},
            "bounds": {"min": list(self.bounds[0]), "max": list(self.bounds[1])},
        }


def parse_mesh_bytes(data: bytes, suffix: str, name: str, max_triangles: int) -> MeshData:
    """Parse a mesh file's bytes, weld it and normalise it to the unit sphere."""
    return read_mesh_file(data, suffix, name, max_triangles).mesh


def read_mesh_file(
    data: bytes,
    suffix: str,
    name: str,
    max_triangles: int,
    resources: Resources | None = None,
) -> MeshFile:
    """Parse a mesh file's bytes (``resources``: a glTF's external files, where it has them)."""
    suffix = suffix.lower().lstrip(".")
    if suffix not in MESH_SUFFIXES:
        raise MeshError(
            f"unsupported mesh format {suffix!r}; use one of {', '.join(MESH_SUFFIXES)}"
        )
    for magic, what in OTHER_FORMATS:
        if data.startswith(magic):
            raise MeshError(other_format_message(f"this is {what}, not a {suffix.upper()} file"))
    if suffix in ("glb", "gltf"):
        # The container by its first bytes: a GLB saved as .gltf (or JSON as .glb) still reads.
        kind = "glb" if data[:4] == b"glTF" else "gltf" if data.lstrip()[:1] == b"{" else suffix
        if kind == "gltf" and b"\0" in data[:65536]:
            raise MeshError(f"not a valid {suffix.upper()} file: it holds binary data, not text")
        parts = read_gltf(data, kind, max_triangles, resources)
        decoded, ignored = tuple(parts.decoded), tuple(parts.ignored)
        names = list(parts.material_names)
        positions, faces, uvs = parts.positions, parts.faces, parts.uvs
        materials = [
            np.full(len(f), m, dtype=np.int32) for f, m in zip(faces, parts.materials, strict=True)
        ]
    else:
        decoded = ignored = ()
        positions, faces, materials, names, uvs = _read_with_trimesh(data, suffix, max_triangles)
    offsets = np.cumsum([0] + [len(p) for p in positions[:-1]])
    pos = np.concatenate(positions)
    if not np.isfinite(pos).all():
        raise MeshError("the mesh has non-finite vertex positions")
    tri = np.concatenate([f + o for f, o in zip(faces, offsets, strict=True)])
    uv = _corner_uv(uvs, faces)
    mesh = make_mesh(pos, tri, np.concatenate(materials), tuple(names), name, uv)
    used = np.zeros(len(pos), dtype=bool)
    used[tri] = True
    placed = pos[used] if used.any() else pos
    bounds = (tuple(placed.min(axis=0).tolist()), tuple(placed.max(axis=0).tolist()))
    mesh = weld(mesh)
    if not mesh.triangle_count:
        raise MeshError("the mesh has only degenerate triangles")
    return MeshFile(normalise(mesh), decoded, ignored, bounds)


def _corner_uv(uvs: list[np.ndarray | None], faces: list[np.ndarray]) -> np.ndarray | None:
    """Per-corner UVs (F, 3, 2) of the parts' faces, where every part has UVs (a mesh has
    UVs or not: a part without them would read (0, 0) everywhere); else None."""
    if not uvs or any(uv is None for uv in uvs):
        return None
    return np.concatenate([uv[f] for uv, f in zip(uvs, faces, strict=True)])  # type: ignore[index]


def _read_with_trimesh(
    data: bytes, suffix: str, max_triangles: int
) -> tuple[
    list[np.ndarray], list[np.ndarray], list[np.ndarray], list[str], list[np.ndarray | None]
]:
    """OBJ, PLY and STL through trimesh: each geometry of the loaded scene (OBJ ``usemtl``
    groups) a material id, merged by material name where the file names them; and each
    part's UVs (OBJ ``vt``, PLY texture coordinates), or None."""
    invalid = f"not a valid {suffix.upper()} file"
    if suffix in TEXT_SUFFIXES and b"\0" in data[:65536]:
        # Binary data in a text format: trimesh would guess an encoding (through
        # charset_normalizer) and parse noise, or fail on the guess itself.
        raise MeshError(f"{invalid}: it holds binary data, not text")
    import trimesh  # here, not at the top: built-ins and cached files never need it (~14 MiB)

    try:
        scene = trimesh.load(io.BytesIO(data), file_type=suffix, force="scene", process=False)
        parts = scene.dump() if isinstance(scene, trimesh.Scene) else [scene]
    except (ImportError, UnicodeError, LookupError):  # no encoding could decode the text
        raise MeshError(f"{invalid}: it is not text in a known encoding") from None
    except Exception as exc:  # trimesh raises many kinds on malformed input
        raise MeshError(f"{invalid}: {exc}") from None
    parts = [p for p in parts if isinstance(p, trimesh.Trimesh) and len(p.faces)]
    if not parts:
        raise MeshError(f"{invalid}: it contains no triangles")
    total = sum(len(p.faces) for p in parts)
    if total > max_triangles:
        raise MeshError(f"the mesh has {total} triangles, more than the limit of {max_triangles}")
    names: list[str] = []
    positions, faces, materials = [], [], []
    uvs: list[np.ndarray | None] = []
    for part in parts:
        material = getattr(getattr(part, "visual", None), "material", None)
        label = getattr(material, "name", None) or part.metadata.get("name") or "default"
        if label not in names:
            names.append(label)
        positions.append(np.asarray(part.vertices, dtype=np.float64))
        faces.append(np.asarray(part.faces, dtype=np.int64))
        materials.append(np.full(len(part.faces), names.index(label), dtype=np.int32))
        uv = getattr(getattr(part, "visual", None), "uv", None)
        uv = None if uv is None else np.asarray(uv, dtype=np.float64)
        ok = uv is not None and uv.shape == (len(part.vertices), 2) and np.isfinite(uv).all()
        uvs.append(uv if ok else None)
    return positions, faces, materials, names, uvs


def upright(mesh: MeshData, up: str) -> MeshData:
    """A mesh modelled with ``up`` ("y" or "z") as its up axis, turned so that up is +Y: for
    "z" a rotation of -90° about X, (x, y, z) -> (x, z, -y) (a rotation: the winding stays)."""
    if up == "y":
        return mesh
    if up != "z":
        raise MeshError(f"unknown up axis {up!r}; use y or z")
    p = mesh.positions
    turned = np.stack([p[:, 0], p[:, 2], -p[:, 1]], axis=1)
    return make_mesh(
        turned, mesh.faces, mesh.face_material, mesh.material_names, mesh.name, mesh.uv
    )


def folder_resources(folder: Path) -> Resources:
    """A glTF's external files from its own folder: a plain name there, nothing else."""

    def read(uri: str) -> bytes | None:
        if not uri or "/" in uri or "\\" in uri or uri.startswith(".") or ":" in uri:
            return None
        path = folder / uri
        return path.read_bytes() if path.is_file() and not path.is_symlink() else None

    return read


def resolve_mesh(
    source: str,
    detail: int | None,
    meshes_dir: Path,
    uploads_dir: Path,
    max_triangles: int,
    up: str = "y",
) -> MeshData:
    """Load what a MeshSpec.source names (names were validated by the preset model), turned
    upright by its ``up`` axis."""
    return upright(_resolve(source, detail, meshes_dir, uploads_dir, max_triangles), up)


def _resolve(
    source: str, detail: int | None, meshes_dir: Path, uploads_dir: Path, max_triangles: int
) -> MeshData:
    kind, _, name = source.partition(":")
    if kind == "builtin":
        try:
            mesh = load_builtin(name, detail)
        except (KeyError, ValueError) as exc:
            raise MeshError(str(exc).strip("'\"")) from None
        if mesh.triangle_count > max_triangles:
            raise MeshError(f"{source} at detail {detail} exceeds {max_triangles} triangles")
        return mesh
    folder = {"file": meshes_dir, "upload": uploads_dir}.get(kind)
    if folder is None:
        raise MeshError(f"unknown mesh source kind {kind!r}")
    path = (folder / name).resolve()
    if path.parent != folder.resolve() or not path.is_file():
        raise MeshError(f"mesh {source!r} not found in {folder}")
    resources = folder_resources(path.parent) if kind == "file" else None  # uploads come alone
    return read_mesh_file(path.read_bytes(), path.suffix, path.stem, max_triangles, resources).mesh
