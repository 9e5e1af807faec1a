"""Which triangles of an ink draw a view needs (pure numpy, no GL).

On llvmpipe vertex work and triangle set-up run on one thread, so an ink method that draws the
whole mesh (or five times it, for edge expansion) costs a frame of its own, though all but a
thin band of it is culled or hidden behind the surface. Two selections, made per view on the
CPU:

- ``grazing_faces`` (the surface angle): the ink is where the interpolated normal has
  ``|n·v|`` below a threshold; a face whose corners all have ``n·v`` beyond it on one side (by
  a margin for the view vector's turn over the face and the normal's over a pixel) can put no
  ink anywhere, so it need not be drawn: the same image.
- ``silhouette_local`` (edge expansion, the shell): the moved geometry shows only as a band
  beyond the silhouette. Drawn: every triangle touching a vertex of a silhouette edge (the
  method's own geometry there: offset faces, gap quads, vertex fans) and, along each
  silhouette edge, the strip its back face's offset sweeps from the edge to where the edge
  moves (two triangles each way round; culling keeps the back-facing pair). On a finely
  tessellated smooth mesh the band is otherwise covered by the offset copies of several rings
  of back faces behind the contour, which the strip stands in for; on a hard-edged mesh the
  strip is part of the back face's own copy. The band is the same width; its pixels may differ
  where faces far from the contour poked out before.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .edge_table import EdgeTable
    from .mesh import MeshData

GRAZING_MARGIN = 0.02  # of |n·v|: the view vector's turn over a face (perspective)


@dataclass(frozen=True)
class ViewCamera:
    """The view as the scene uniforms give it, in the mesh's own (object) space."""

    mvp: np.ndarray  # (4, 4) object to clip
    eye: np.ndarray  # (3,) the eye, object space
    forward: np.ndarray  # (3,) the view direction, object space
    orthographic: bool
    width: int
    height: int
    proj_y: float  # the projection's [1][1]: pixels per unit at clip w = 1 are proj_y * H / 2

    @classmethod
    def from_uniforms(cls, common: dict[str, Any]) -> ViewCamera:
        def mat(name: str) -> np.ndarray:  # the uniforms are column-major tuples
            return np.asarray(common[name], dtype=np.float64).reshape(4, 4).T

        model, view, proj = mat("u_model"), mat("u_view"), mat("u_proj")
        to_object = np.linalg.inv(model)
        eye = (to_object @ np.array([*common["u_eye"], 1.0]))[:3]
        forward = to_object[:3, :3] @ np.asarray(common["u_view_dir"], dtype=np.float64)
        w, h = common["u_resolution"]
        return cls(
            proj @ view @ model,
            eye,
            forward,
            bool(common["u_orthographic"]),
            int(w),
            int(h),
            float(proj[1, 1]),
        )


def _project(cam: ViewCamera, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(V, 2) pixel coordinates and (V,) clip w of object-space points."""
    clip = positions.astype(np.float64) @ cam.mvp[:3, :3].T + cam.mvp[:3, 3]
    w = positions.astype(np.float64) @ cam.mvp[3, :3] + cam.mvp[3, 3]
    safe = np.where(w > 0, w, 1.0)
    xy = np.empty((len(positions), 2))
    xy[:, 0] = (clip[:, 0] / safe + 1.0) * (cam.width / 2)
    xy[:, 1] = (clip[:, 1] / safe + 1.0) * (cam.height / 2)
    return xy, w


def grazing_faces(
    positions: np.ndarray, normals: np.ndarray, corners: np.ndarray, cam: ViewCamera, t: float
) -> np.ndarray:
    """(F,) True where a face (``corners``: (F, 3) rows of ``positions``/``normals``, float32,
    object space) may have a fragment with |n·v| < t: unless all its corners have n·v >= t +
    margin, or all <= -(t + margin)."""
    if cam.orthographic:
        ndotv = normals @ -cam.forward.astype(np.float32)
    else:
        to_eye = cam.eye.astype(np.float32) - positions
        ndotv = np.einsum("ij,ij->i", normals, to_eye) / np.sqrt(
            np.einsum("ij,ij->i", to_eye, to_eye)
        )
    lim = t + GRAZING_MARGIN
    side = (ndotv >= lim).astype(np.int8) - (ndotv <= -lim).astype(np.int8)  # 1, -1, 0
    c = side[corners]
    total = c[:, 0] + c[:, 1] + c[:, 2]
    return (total != 3) & (total != -3)


def grow_by_a_ring(faces: np.ndarray, chosen: np.ndarray, vertex_count: int) -> np.ndarray:
    """``chosen`` (F,) with every face that shares a vertex with a chosen one: under MSAA a
    fragment is shaded at the pixel centre, which may lie beyond its triangle, in a neighbour,
    and the normal extrapolated there may be under the threshold."""
    near = np.zeros(vertex_count, dtype=bool)
    near[faces[chosen].reshape(-1)] = True
    return near[faces[:, 0]] | near[faces[:, 1]] | near[faces[:, 2]]


@dataclass(frozen=True)
class SilhouetteRows:
    """What ``silhouette_local`` needs of one buffer, built once. For every edge between two
    faces the buffer draws (``pairs``: its two faces), the rows of the edge's ends in each face
    (``ends``: (P, 2 faces, 2 ends)); each face's plane (unit normal, offset: facing without
    touching its corners); the buffer's triangles and, per mesh vertex, those that touch it
    (CSR: ``touching[start[v]:start[v + 1]]``); ``still``: the offset of each row's copy with a
    zero normal (the buffer's rows are followed by those copies)."""

    pairs: np.ndarray  # (P, 2) face ids
    vertices: np.ndarray  # (P, 2) the edge's mesh vertices
    ends: np.ndarray  # (P, 2, 2) rows
    normal: np.ndarray  # (F, 3) float32
    offset: np.ndarray  # (F,) float32, n·p for any point p of the face
    triangles: np.ndarray  # (T, 3) rows
    start: np.ndarray
    touching: np.ndarray
    still: int

    @classmethod
    def build(
        cls,
        mesh: MeshData,
        table: EdgeTable,
        face_rows: np.ndarray,
        triangles: np.ndarray,
        corner_vertex: np.ndarray,
        still: int,
    ) -> SilhouetteRows:
        """``face_rows``: (F, 3) the rows of each mesh face's corners (-1: not drawn);
        ``corner_vertex``: (T, 3) the mesh vertex under each triangle corner."""
        f0, f1 = table.faces[:, 0], np.maximum(table.faces[:, 1], 0)
        ok = (table.faces[:, 1] >= 0) & (face_rows[f0, 0] >= 0) & (face_rows[f1, 0] >= 0)
        pairs = np.stack([f0[ok], f1[ok]], axis=1)
        vertices = table.edges[ok]
        ends = np.empty((len(pairs), 2, 2), dtype=np.int64)
        for side in range(2):
            tri = mesh.faces[pairs[:, side]]
            for end in range(2):
                slot = np.argmax(tri == vertices[:, end, None], axis=1)
                ends[:, side, end] = face_rows[pairs[:, side], slot]
        normal = table.face_normal.astype(np.float32)
        corner = mesh.positions[mesh.faces[:, 0]].astype(np.float32)
        offset = np.einsum("ij,ij->i", normal, corner)
        vertex = corner_vertex.reshape(-1)
        order = np.argsort(vertex, kind="stable")
        counts = np.bincount(vertex, minlength=mesh.vertex_count)
        start = np.concatenate([[0], np.cumsum(counts)])
        touching = (order // 3).astype(np.int64)
        return cls(pairs, vertices, ends, normal, offset, triangles, start, touching, still)


def silhouette_local(geometry: SilhouetteRows, cam: ViewCamera) -> np.ndarray:
    """uint32 indices (three per triangle) of what the view needs of a silhouette-local draw
    (see the module docstring): silhouette edges have one face toward the eye, one away."""
    g = geometry
    if cam.orthographic:
        front = g.normal @ -cam.forward.astype(np.float32) > 0
    else:
        front = g.normal @ cam.eye.astype(np.float32) - g.offset > 0
    first = front[g.pairs[:, 0]]
    sil = np.flatnonzero(first != front[g.pairs[:, 1]])
    # The back face's rows of the edge's two ends (column 0 when the first face looks away).
    side = first[sil].astype(np.intp)
    ru, rv = g.ends[sil, side, 0], g.ends[sil, side, 1]
    su, sv = ru + g.still, rv + g.still
    strips = np.stack([su, sv, rv, su, rv, ru, su, rv, sv, su, ru, rv], axis=1)
    # Where two silhouette edges meet, the wedge between their strips' ends: (the vertex in
    # place, its copy moved with one edge's back face, with the other's), both ways round.
    vertex = g.vertices[sil].reshape(-1)
    row = np.stack([ru, rv], axis=1).reshape(-1)
    order = np.argsort(vertex, kind="stable")
    vertex, row = vertex[order], row[order]
    pair = np.flatnonzero(vertex[1:] == vertex[:-1])
    r1, r2 = row[pair], row[pair + 1]
    joints = np.stack([r1 + g.still, r1, r2, r1 + g.still, r2, r1], axis=1)

    # The triangles around the silhouette's vertices (one ring), drawn as they are.
    keep = np.zeros(len(g.triangles), dtype=bool)
    keep[g.touching[_spans(g.start, np.unique(g.vertices[sil]))]] = True
    local = g.triangles[keep].reshape(-1)
    return np.concatenate([local, strips.reshape(-1), joints.reshape(-1)]).astype(np.uint32)


def _spans(start: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Positions start[i]..start[i + 1] - 1 for every i in ``ids``, concatenated (CSR rows)."""
    lo = start[ids]
    count = start[ids + 1] - lo
    total = int(count.sum())
    return np.repeat(lo - np.cumsum(count) + count, count) + np.arange(total)


def with_still_rows(rows: np.ndarray, normal: slice) -> np.ndarray:
    """``rows`` followed by copies whose ``normal`` columns are zero (offset 0: in place)."""
    still = rows.copy()
    still[:, normal] = 0.0
    return np.concatenate([rows, still])
