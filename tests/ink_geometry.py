"""Where ink belongs, worked out in numpy from the mesh and the camera, never from an ink
shader: the silhouette and crease edges of a view as points on screen (the silhouette where one
face of an edge looks at the eye and the other away, as the lecture defines it), and measures of
a rendered image against them: how far each ink pixel lies from the nearest such point, and how
wide the stroke runs across an edge. The plain surface's G-buffer only says which points are
visible (a point hidden behind the surface has no ink to show)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from server.preset import Preset
from server.render.camera import CameraMatrices, camera_matrices
from server.render.meshes.edge_table import BORDER, CREASE, DEGENERATE, MATERIAL
from server.render.meshes.edges import edge_table
from server.render.meshes.mesh import MeshData
from server.render.renderer import Renderer

STEP = 0.5  # px between the points sampled along an edge
RUN_STEP = 0.125  # px between the lookups along a stroke's cross-section


@dataclass
class View:
    """A preset's mesh and camera, and the plain surface as the G-buffer has it."""

    mesh: MeshData
    cam: CameraMatrices
    width: int
    height: int
    depth: np.ndarray  # (H, W) view depth of the surface, top row first; inf on the background
    normal: np.ndarray  # (H, W, 3) view-space unit normal of the surface

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World points (N, 3) to pixel coordinates (N, 2; x right, y down, pixel centres at
        .5) and their view depth (N,)."""
        h = np.c_[points, np.ones(len(points))]
        view = h @ self.cam.view.T
        clip = view @ self.cam.proj.T
        ndc = clip[:, :2] / clip[:, 3:4]
        xy = np.c_[(ndc[:, 0] + 1) * self.width / 2, (1 - ndc[:, 1]) * self.height / 2]
        return xy, -view[:, 2]

    def background(self, xy: np.ndarray) -> np.ndarray:
        """(N,) True where the pixel under each point shows no surface (or lies off screen)."""
        j, i = np.floor(xy[:, 0]).astype(int), np.floor(xy[:, 1]).astype(int)
        inside = (i >= 0) & (i < self.height) & (j >= 0) & (j < self.width)
        out = np.ones(len(xy), dtype=bool)
        out[inside] = ~np.isfinite(self.depth[i[inside], j[inside]])
        return out

    def visible(self, xy: np.ndarray, depth: np.ndarray, tolerance: float = 0.02) -> np.ndarray:
        """(N,) True where a surface point is not behind the surface: no nearer than the
        farthest surface (or background) among the 3x3 pixels around it, within
        ``tolerance`` world units."""
        far = np.pad(self.depth, 1, constant_values=np.inf)
        h, w = self.depth.shape
        farthest = np.max([far[i : i + h, j : j + w] for i in range(3) for j in range(3)], axis=0)
        j, i = np.floor(xy[:, 0]).astype(int), np.floor(xy[:, 1]).astype(int)
        inside = (i >= 0) & (i < h) & (j >= 0) & (j < w)
        ok = np.zeros(len(xy), dtype=bool)
        ok[inside] = depth[inside] <= farthest[i[inside], j[inside]] + tolerance
        return ok


def view_of(renderer: Renderer, preset: Preset) -> View:
    """The preset's view; the G-buffer comes from rendering its ``normal`` target."""
    assert preset.scene.mesh.rotation == (0.0, 0.0, 0.0), "the projection assumes no rotation"
    renderer.render(preset, "normal")
    g = renderer.read_float(renderer.last_targets["gbuffer"])
    cam = camera_matrices(preset.scene.camera, preset.width, preset.height)
    depth = cam.near + g[..., 3].astype(np.float64) * (cam.far - cam.near)
    depth[g[..., 3] >= 1.0] = np.inf
    normal = g[..., :3].astype(np.float64) * 2 - 1
    normal /= np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-9)
    mesh = renderer.mesh(preset.scene.mesh.source, preset.scene.mesh.detail)
    return View(mesh, cam, preset.width, preset.height, depth, normal)


@dataclass
class EdgePoints:
    """Points sampled every STEP px along some edges' projections, the visible ones kept."""

    xy: np.ndarray  # (N, 2) pixels
    edge: np.ndarray  # (N,) the edge each point lies on (index into the chosen edges)
    across: np.ndarray  # (N, 2) unit screen direction across the edge (see edge_points)
    along: np.ndarray  # (N,) where on its edge, 0..1

    def __len__(self) -> int:
        return len(self.xy)


def edge_kinds(view: View, crease_angle: float = 60.0) -> tuple[np.ndarray, ...]:
    """(silhouette, crease, classed) masks over the edge table: a silhouette has one face
    toward the eye (seen from the edge's midpoint) and one away; a crease (the table's class:
    border and degenerate edges are neither) is counted where both its faces look at the eye;
    classed edges are those of any view-independent class (border, crease, material)."""
    table = edge_table(view.mesh, crease_angle)
    ends = view.mesh.positions[table.edges].astype(np.float64)
    mid = ends.mean(axis=1)
    if view.cam.orthographic:
        to_eye = np.broadcast_to(-view.cam.forward, mid.shape)
    else:
        to_eye = view.cam.eye - mid
    facing = np.einsum("ekj,ej->ek", table.normals.astype(np.float64), to_eye) > 0
    plain = (table.classes & int(BORDER | DEGENERATE)) == 0
    silhouette = plain & (facing[:, 0] != facing[:, 1])
    crease = plain & ((table.classes & int(CREASE)) != 0) & facing.all(axis=1)
    classed = (table.classes & int(BORDER | CREASE | MATERIAL)) != 0
    return silhouette, crease, classed


def edge_points(view: View, chosen: np.ndarray, crease_angle: float = 60.0) -> EdgePoints:
    """The visible points of the ``chosen`` edges (a mask over the edge table). ``across`` is
    the edge's screen perpendicular on the side its back face's normal points to (outward, for
    a silhouette; for an edge between two front faces, toward the less facing one)."""
    table = edge_table(view.mesh, crease_angle)
    index = np.flatnonzero(chosen)
    ends = view.mesh.positions[table.edges[index]].astype(np.float64)  # (K, 2, 3)
    xy, depth = view.project(ends.reshape(-1, 3))
    xy, depth = xy.reshape(-1, 2, 2), depth.reshape(-1, 2)
    length = np.linalg.norm(xy[:, 1] - xy[:, 0], axis=1)
    count = np.maximum(np.ceil(length / STEP).astype(int), 1)
    edge = np.repeat(np.arange(len(index)), count)
    start = np.cumsum(count) - count
    t = (np.arange(count.sum()) - np.repeat(start, count) + 0.5) / np.repeat(count, count)
    points = xy[edge, 0] + t[:, None] * (xy[edge, 1] - xy[edge, 0])
    if view.cam.orthographic:  # depth is affine in screen space; in perspective 1/depth is
        z = depth[edge, 0] + t * (depth[edge, 1] - depth[edge, 0])
    else:
        z = 1 / (1 / depth[edge, 0] + t * (1 / depth[edge, 1] - 1 / depth[edge, 0]))
    run = xy[:, 1] - xy[:, 0]
    across = np.c_[-run[:, 1], run[:, 0]] / np.maximum(length, 1e-9)[:, None]
    # Outward for silhouettes: toward the back face's normal, projected.
    mid = ends.mean(axis=1)
    to_eye = (
        np.broadcast_to(-view.cam.forward, mid.shape)
        if view.cam.orthographic
        else view.cam.eye - mid
    )
    normals = table.normals[index].astype(np.float64)
    back = np.where(
        (np.einsum("ej,ej->e", normals[:, 0], to_eye) > 0)[:, None], normals[:, 1], normals[:, 0]
    )
    tip, _ = view.project(mid + 1e-3 * back)
    base, _ = view.project(mid)
    flip = np.einsum("ej,ej->e", tip - base, across) < 0
    across[flip] *= -1
    keep = view.visible(points, z)
    return EdgePoints(points[keep], edge[keep], across[edge[keep]], t[keep])


def distance_to(points: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """(N,) distance from each of ``points`` (N, 2) to the nearest of ``targets`` (M, 2)."""
    if not len(targets):
        return np.full(len(points), np.inf)
    out = np.empty(len(points))
    for lo in range(0, len(points), 512):
        d = points[lo : lo + 512, None, :] - targets[None, :, :]
        out[lo : lo + 512] = np.sqrt((d**2).sum(-1).min(axis=1))
    return out


def ink_mask(pixels: np.ndarray) -> np.ndarray:
    """(H, W) True on ink: darker than half grey on a white scene."""
    return pixels.astype(np.float64).mean(axis=2) < 128


def far_from(ink: np.ndarray, band: np.ndarray, limit: float) -> int:
    """How many ink pixels lie farther than ``limit`` px from every point of ``band``."""
    i, j = np.nonzero(ink)
    centres = np.c_[j + 0.5, i + 0.5]
    return int((distance_to(centres, band) > limit).sum())


def run_widths(ink: np.ndarray, points: EdgePoints, reach: float) -> np.ndarray:
    """(N,) length in px of the ink run across the edge at each point: the contiguous ink along
    ``across`` through the ink nearest the point, within ``reach`` px either side. NaN where no
    ink lies within 1 px of the point."""
    h, w = ink.shape
    t = np.arange(-reach, reach + RUN_STEP / 2, RUN_STEP)
    samples = points.xy[:, None, :] + t[None, :, None] * points.across[:, None, :]
    j, i = np.floor(samples[..., 0]).astype(int), np.floor(samples[..., 1]).astype(int)
    inside = (i >= 0) & (i < h) & (j >= 0) & (j < w)
    hit = np.zeros(samples.shape[:2], dtype=bool)
    hit[inside] = ink[i[inside], j[inside]]
    near = np.abs(t) <= 1.0
    out = np.full(len(points), np.nan)
    for k in range(len(points)):
        seeds = np.flatnonzero(hit[k] & near)
        if not len(seeds):
            continue
        seed = seeds[np.argmin(np.abs(t[seeds]))]
        lo = hi = seed
        while lo > 0 and hit[k, lo - 1]:
            lo -= 1
        while hi < len(t) - 1 and hit[k, hi + 1]:
            hi += 1
        out[k] = (hi - lo + 1) * RUN_STEP
    return out


def clear_outside(view: View, points: EdgePoints, reach: float) -> np.ndarray:
    """(N,) True where the screen beyond a silhouette point, from 1.5 px out to ``reach`` px
    along ``across``, shows only background: a stroke there can be measured alone."""
    ok = np.ones(len(points), dtype=bool)
    for t in np.arange(1.5, reach + 1e-9, 0.5):
        ok &= view.background(points.xy + t * points.across)
    return ok


def alone(points: EdgePoints, others: np.ndarray, reach: float) -> np.ndarray:
    """(N,) True where no point of another edge (``others``: points of all drawn edges with
    their edge ids, as an EdgePoints) lies within ``reach`` px."""
    ok = np.empty(len(points), dtype=bool)
    for lo in range(0, len(points), 256):
        d = np.linalg.norm(points.xy[lo : lo + 256, None] - others.xy[None], axis=-1)
        other = points.edge[lo : lo + 256, None] != others.edge[None]
        ok[lo : lo + 256] = ~((d < reach) & other).any(axis=1)
    return ok


def polyhedron_obj(name: str) -> bytes:
    """A regular icosahedron or octahedron as OBJ text, faces counter-clockwise from outside."""
    if name == "octahedron":
        verts = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
        faces = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5)]
        faces.append((0, 3, 5))
    else:
        g = (1 + 5**0.5) / 2
        verts = [(-1, g, 0), (1, g, 0), (-1, -g, 0), (1, -g, 0), (0, -1, g), (0, 1, g)]
        verts += [(0, -1, -g), (0, 1, -g), (g, 0, -1), (g, 0, 1), (-g, 0, -1), (-g, 0, 1)]
        faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9)]
        faces += [(5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2)]
        faces += [(3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10)]
        faces += [(8, 6, 7), (9, 8, 1)]
    lines = [f"v {x} {y} {z}" for x, y, z in verts]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return ("\n".join(lines) + "\n").encode()
