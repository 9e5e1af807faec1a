"""The edge table's shape: every undirected edge of a mesh once, its faces, normals and class
bits. edges.py builds and caches it; edge_geometry.py turns it into GPU rows; both take the
type from here."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntFlag

import numpy as np


class EdgeClass(IntFlag):
    """Bits of ``EdgeTable.classes``; an edge may carry several (the part's boss foot, a 90°
    fold between steel and brass, is CREASE | MATERIAL)."""

    BORDER = 1  # used by exactly one face
    CREASE = 2  # n1·n2 < cos(crease angle), or non-manifold
    MATERIAL = 4  # its faces carry different face_material ids
    NONMANIFOLD = 8  # used by three or more faces
    DEGENERATE = 16  # no face of the edge has a normal: normals are zero


BORDER, CREASE, MATERIAL = EdgeClass.BORDER, EdgeClass.CREASE, EdgeClass.MATERIAL
NONMANIFOLD, DEGENERATE = EdgeClass.NONMANIFOLD, EdgeClass.DEGENERATE


@dataclass(frozen=True, eq=False)
class EdgeTable:
    """Every undirected edge of a mesh once, with what the edge techniques need.

    edges: (E, 2) int32 vertex ids, in the direction the edge's first face traverses it.
    faces: (E, 2) int32, the first two faces using the edge in face order; -1 where none.
    normals: (E, 2, 3) float32 unit normals of those faces (border: n2 = n1; see the module
        docstring for faces without a normal).
    classes: (E,) uint8 EdgeClass bits. uses: (E,) int32 how many faces use the edge.
    face_normal: (F, 3) float32 unit normal per face, zero for a face without one.
    crease_angle: θ in degrees, the angle BETWEEN THE FACE NORMALS above which an edge is a
        crease: n1·n2 < cos θ (not the dihedral angle between the faces, which is 180° - θ;
        θ = 0° marks every fold, 180° none).
    """

    edges: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    classes: np.ndarray
    uses: np.ndarray
    face_normal: np.ndarray
    crease_angle: float

    @property
    def edge_count(self) -> int:
        return int(len(self.edges))

    @property
    def nbytes(self) -> int:
        arrays = (self.edges, self.faces, self.normals, self.classes, self.uses, self.face_normal)
        return sum(a.nbytes for a in arrays)

    def mask(self, cls: EdgeClass) -> np.ndarray:
        """(E,) bool: the edges carrying any bit of ``cls``."""
        return (self.classes & int(cls)) != 0

    def counts(self) -> dict[str, int]:
        """Edges in total and per class, e.g. {"edges": 18, "border": 0, "crease": 12, ...}."""
        out = {"edges": self.edge_count}
        for cls in EdgeClass:
            out[str(cls.name).lower()] = int(self.mask(cls).sum())
        return out
