"""Resolve a preset's mesh source to MeshData: built-ins, files and uploads (via trimesh).

User files are read with trimesh; each geometry of the loaded scene (OBJ ``usemtl`` groups, glTF
primitives) becomes a material id, merged by material name where the file names them.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .builtin import load_builtin
from .catalog import MESH_SUFFIXES
from .geometry import normalise, weld
from .mesh import MeshData, MeshError, make_mesh

TEXT_SUFFIXES = ("obj", "gltf")  # formats that are text only (PLY and STL have binary forms)

__all__ = ["MESH_SUFFIXES", "MeshError", "parse_mesh_bytes", "resolve_mesh"]


def parse_mesh_bytes(data: bytes, suffix: str, name: str, max_triangles: int) -> MeshData:
    """Parse a mesh file's bytes, weld it and normalise it to the unit sphere."""
    suffix = suffix.lower().lstrip(".")
    if suffix not in MESH_SUFFIXES:
        raise MeshError(
            f"unsupported mesh format {suffix!r}; use one of {', '.join(MESH_SUFFIXES)}"
        )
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
    offset = 0
    for part in parts:
        material = getattr(getattr(part, "visual", None), "material", None)
        label = getattr(material, "name", None) or part.metadata.get("name") or "default"
        if label not in names:
            names.append(label)
        positions.append(np.asarray(part.vertices, dtype=np.float64))
        faces.append(np.asarray(part.faces, dtype=np.int64) + offset)
        materials.append(np.full(len(part.faces), names.index(label), dtype=np.int32))
        offset += len(part.vertices)
    pos = np.concatenate(positions)
    if not np.isfinite(pos).all():
        raise MeshError("the mesh has non-finite vertex positions")
    mesh = make_mesh(pos, np.concatenate(faces), np.concatenate(materials), tuple(names), name)
    mesh = weld(mesh)
    if not mesh.triangle_count:
        raise MeshError("the mesh has only degenerate triangles")
    return normalise(mesh)


def resolve_mesh(
    source: str, detail: int | None, meshes_dir: Path, uploads_dir: Path, max_triangles: int
) -> MeshData:
    """Load what a MeshSpec.source names. Names were validated by the preset model."""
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
    return parse_mesh_bytes(path.read_bytes(), path.suffix, path.stem, max_triangles)
