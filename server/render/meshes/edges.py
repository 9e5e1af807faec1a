"""TEMPORARY stand-in (lead's scratch, replaced by h-edges' module on merge)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .geometry import face_normals
from .mesh import MeshData

BORDER, CREASE, MATERIAL, NONMANIFOLD = 1, 2, 4, 8


@dataclass
class EdgeTable:
    edges: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    classes: np.ndarray


def edge_table(mesh: MeshData, crease_angle: float = 60.0) -> EdgeTable:
    f = mesh.faces
    d = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    fid = np.tile(np.arange(len(f)), 3)
    key = np.sort(d, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, fid = key[order], fid[order]
    start = np.ones(len(key), bool)
    start[1:] = (key[1:] != key[:-1]).any(1)
    idx = np.cumsum(start) - 1
    E = int(idx[-1]) + 1 if len(idx) else 0
    edges = key[start]
    faces = -np.ones((E, 2), np.int64)
    first = np.flatnonzero(start)
    faces[:, 0] = fid[first]
    second = first + 1
    ok = second < len(key)
    ok[ok] = idx[second[ok]] == np.arange(E)[ok]
    faces[ok, 1] = fid[second[ok]]
    unit, _ = face_normals(mesh)
    n1 = unit[faces[:, 0]]
    n2 = np.where(faces[:, 1:] >= 0, unit[np.maximum(faces[:, 1], 0)], n1)
    cls = np.zeros(E, np.int32)
    cls[faces[:, 1] < 0] |= BORDER
    cls[(np.einsum("ij,ij->i", n1, n2) < math.cos(math.radians(crease_angle)))] |= CREASE
    m = mesh.face_material
    cls[(faces[:, 1] >= 0) & (m[faces[:, 0]] != m[np.maximum(faces[:, 1], 0)])] |= MATERIAL
    return EdgeTable(edges, faces, np.stack([n1, n2], 1), cls)


def edge_line_rows(mesh: MeshData, t: EdgeTable) -> np.ndarray:
    rows = np.zeros((len(t.edges), 2, 10), np.float32)
    rows[:, :, 0:3] = mesh.positions[t.edges]
    rows[:, :, 3:6] = t.normals[:, None, 0]
    rows[:, :, 6:9] = t.normals[:, None, 1]
    rows[:, :, 9] = t.classes[:, None]
    return rows.reshape(-1, 10)


def expansion_rows(mesh: MeshData, t: EdgeTable) -> np.ndarray:
    unit, _ = face_normals(mesh)
    faces = np.zeros((len(mesh.faces), 3, 6), np.float32)
    faces[:, :, 0:3] = mesh.positions[mesh.faces]
    faces[:, :, 3:6] = unit[:, None]
    inner = t.faces[:, 1] >= 0
    e, fa = t.edges[inner], t.faces[inner]
    na, nb = unit[fa[:, 0]], unit[fa[:, 1]]
    p0, p1 = mesh.positions[e[:, 0]], mesh.positions[e[:, 1]]
    q = np.zeros((len(e), 6, 6), np.float32)
    corners = [(p0, na), (p1, na), (p1, nb), (p0, na), (p1, nb), (p0, nb)]
    for k, (p, n) in enumerate(corners):
        q[:, k, 0:3] = p
        q[:, k, 3:6] = n
    return np.concatenate([faces.reshape(-1, 6), q.reshape(-1, 6)])
