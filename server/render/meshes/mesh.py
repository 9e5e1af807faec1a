"""The mesh as the render core sees it: welded triangles plus per-face material ids.

Everything that needs topology (normals, crease/border/material edges, silhouettes) works on
the welded form; GPU buffers are derived from it (see ``buffers.py``), never the other way round.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np


class MeshError(ValueError):
    """A mesh that cannot be used: unknown name, unreadable file, over a limit (a 422)."""


@dataclass(frozen=True)
class MeshData:
    """An indexed triangle mesh.

    positions: (V, 3) float32; faces: (F, 3) int32 indices into positions, counter-clockwise
    seen from outside; face_material: (F,) int32 material id per face (0 when the source has one
    material); material_names: one name per material id; uv: (F, 3, 2) float32 texture
    coordinates per triangle corner, or None (no UVs). UVs are per corner, not per vertex, so
    a UV seam is no seam in the welded topology (edges, silhouettes and normals ignore them).
    """

    positions: np.ndarray
    faces: np.ndarray
    face_material: np.ndarray
    material_names: tuple[str, ...] = ("default",)
    name: str = "mesh"
    uv: np.ndarray | None = None
    _digest: list[str] = field(default_factory=list, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.positions.ndim != 2 or self.positions.shape[1] != 3:
            raise ValueError(f"positions must be (V, 3), got {self.positions.shape}")
        if self.faces.ndim != 2 or self.faces.shape[1] != 3:
            raise ValueError(f"faces must be (F, 3), got {self.faces.shape}")
        if self.face_material.shape != (self.faces.shape[0],):
            raise ValueError("face_material must hold one id per face")
        if len(self.faces) and (self.faces.min() < 0 or self.faces.max() >= len(self.positions)):
            raise ValueError("face index out of range")
        if self.uv is not None and self.uv.shape != (self.faces.shape[0], 3, 2):
            raise ValueError(f"uv must be (F, 3, 2), got {self.uv.shape}")

    @property
    def triangle_count(self) -> int:
        return int(self.faces.shape[0])

    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    def digest(self) -> str:
        """Content hash, used as the cache key of everything derived from this mesh."""
        if not self._digest:
            h = hashlib.sha256()
            for arr in (self.positions, self.faces, self.face_material):
                h.update(np.ascontiguousarray(arr).tobytes())
            if self.uv is not None:  # a mesh without UVs keeps the digest it had before them
                h.update(b"uv")
                h.update(np.ascontiguousarray(self.uv).tobytes())
            self._digest.append(h.hexdigest()[:32])
        return self._digest[0]


def make_mesh(
    positions: np.ndarray,
    faces: np.ndarray,
    face_material: np.ndarray | None = None,
    material_names: tuple[str, ...] | None = None,
    name: str = "mesh",
    uv: np.ndarray | None = None,
) -> MeshData:
    """Build a MeshData with the dtypes the rest of the core expects (``uv``: per corner,
    anything that reshapes to (F, 3, 2))."""
    pos = np.ascontiguousarray(positions, dtype=np.float32).reshape(-1, 3)
    tri = np.ascontiguousarray(faces, dtype=np.int32).reshape(-1, 3)
    mat = (
        np.zeros(len(tri), dtype=np.int32)
        if face_material is None
        else np.ascontiguousarray(face_material, dtype=np.int32).reshape(-1)
    )
    count = int(mat.max()) + 1 if len(mat) else 1
    names = material_names or tuple(f"material{i}" if i else "default" for i in range(count))
    if len(names) < count:
        names = tuple(names) + tuple(f"material{i}" for i in range(len(names), count))
    corner_uv = None if uv is None else np.ascontiguousarray(uv, dtype=np.float32).reshape(-1, 3, 2)
    return MeshData(pos, tri, mat, tuple(names), name, corner_uv)
