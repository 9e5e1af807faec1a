"""Hidden-line removal against the scene's depth buffer: each drawn edge sampled along its
projection and split into visible (and hidden) pieces.

Each edge is clipped to the view volume in clip space (so no piece lies outside the image or
behind the eye; as on the GPU, an edge with an end at or behind the eye plane is skipped), then
sampled every ``SAMPLE_SPACING_PX`` output pixels along its projection. Window depth is affine
in screen space along a projected line, so a sample at screen parameter u has depth
(1 - u)·d_a + u·d_b. With D the scene pass's depth buffer read back (window depth, 0..1), a
sample is visible when either test passes:

1. at the centre c of the pixel holding it: ``d(c') - DEPTH_EPSILON - slope <= D(c)``, where
   c' is c's foot on the edge (so the edge's own slope along its length costs nothing) and
   ``slope`` how far the edge's own face on c's side of it comes toward the eye between the
   edge and c (exact, from the projected triangle, out to the face's far corner): without it a
   valley crease, whose faces rise toward the eye on both sides, would hide itself. The
   epsilon only absorbs the depth buffer's rounding, so a hidden crease ending on the outline
   shows no stub past the corner;
2. for silhouettes and borders only: ``d - offset <= max D`` over the 3x3 pixels around the
   sample, with ``offset`` the explicit-edges technique's ``depth_offset`` halved into window
   depth (the GPU's own pull toward the eye). An outline has nothing of its own surface on
   its far side, so there the depth buffer shows what lies behind it; this is how the GPU's
   outward silhouette quads pass their depth test (so an outline just behind a surface shows
   as it does on screen), and it keeps the contour of a curved surface, whose faces near the
   contour are seen edge-on, visible.

Occluders (other parts of the mesh, the mesh's own far side) are nearer than that and hide
what lies behind them. A run of visible samples becomes a piece reaching halfway to the
neighbouring hidden samples, so a piece ends within SAMPLE_SPACING_PX / 2 of where its edge
goes hidden; a piece that does not span its whole edge and is shorter than ``MIN_PIECE_PX`` is
dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..meshes.edge_table import EdgeTable
from .classify import NOT_DRAWN, transform
from .drawing import BORDER, SILHOUETTE, View

SAMPLE_SPACING_PX = 0.5
MIN_PIECE_PX = 1.0
# Test 1's allowance in window depth for the depth buffer's rounding (24 bits) and the float
# error of rasterising it: its slope term already covers the edge's own faces.
DEPTH_EPSILON = 2e-5
# Samples one export may take (about 200 bytes each while it runs): 4 M is 2 million pixels of
# drawn edges at 0.5 px (the teapot at detail 48 with every edge a crease is 1.2 M samples at
# 2048²). Visibility costs 0.23-0.52 µs a sample here (bench/README.md, vector export), so the
# limit keeps it near 2 s under load, within the 5 s deadline beside the depth pass and chaining.
MAX_SAMPLES = 4_000_000


class VectorLimitError(ValueError):
    """The export would take more than its budget (edges or samples); names the limit."""


@dataclass
class Pieces:
    """Straight pieces of edges, visible or hidden, in output pixels (x right, y down).

    start_node / end_node: the mesh vertex an end lies on (>= 0) when the piece reaches its
    edge's end there, otherwise a negative id of its own (it ends where the edge goes hidden or
    leaves the image): chaining joins pieces only at shared vertices."""

    edge: np.ndarray  # (P,) edge index into the table
    kind: np.ndarray  # (P,) class index
    visible: np.ndarray  # (P,) bool
    start: np.ndarray  # (P, 2)
    end: np.ndarray  # (P, 2)
    start_node: np.ndarray  # (P,) int64
    end_node: np.ndarray  # (P,) int64
    samples: int = 0

    def select(self, mask: np.ndarray) -> Pieces:
        return Pieces(
            self.edge[mask],
            self.kind[mask],
            self.visible[mask],
            self.start[mask],
            self.end[mask],
            self.start_node[mask],
            self.end_node[mask],
            self.samples,
        )


def clip_coordinates(world: np.ndarray, view: View) -> np.ndarray:
    """(V, 4) clip-space coordinates of world positions (proj · view · p)."""
    m = view.proj @ view.view
    return transform(world, m[:, :3], m[:, 3])


def clip_segments(c0: np.ndarray, c1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Liang-Barsky in homogeneous coordinates against -w <= x, y, z <= w: for each segment
    c0 -> c1 the parameter range [t0, t1] inside, and whether any of it is (ends at or behind
    the eye plane are out altogether, as the geometry shader skips them)."""
    t0 = np.zeros(len(c0))
    t1 = np.ones(len(c0))
    keep = (c0[:, 3] > 0.0) & (c1[:, 3] > 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        for axis in range(3):
            for sign in (1.0, -1.0):
                f0 = c0[:, 3] + sign * c0[:, axis]
                f1 = c1[:, 3] + sign * c1[:, axis]
                keep &= (f0 >= 0.0) | (f1 >= 0.0)
                t = f0 / (f0 - f1)
                t0 = np.where(f0 < 0.0, np.maximum(t0, t), t0)
                t1 = np.where(f1 < 0.0, np.minimum(t1, t), t1)
    keep &= t0 <= t1
    return t0, t1, keep


def split_edges(
    world: np.ndarray,
    triangles: np.ndarray,
    table: EdgeTable,
    kinds: np.ndarray,
    view: View,
    depth: np.ndarray,
    depth_offset: float,
    hidden: bool = False,
) -> Pieces:
    """The visible pieces of every drawn edge (``kinds`` not NOT_DRAWN), and with ``hidden``
    the hidden pieces too. ``triangles``: the mesh's (F, 3) vertex ids (the table's faces
    index them). ``depth``: (H', W') window depths, row 0 at the BOTTOM (as GL reads it back),
    at the output size or any multiple of it."""
    w, h = view.width, view.height
    dh, dw = depth.shape
    drawn = np.flatnonzero(kinds != NOT_DRAWN)
    clip = clip_coordinates(world, view)
    edges = table.edges[drawn]
    c0, c1 = clip[edges[:, 0]], clip[edges[:, 1]]
    t0, t1, keep = clip_segments(c0, c1)
    drawn, edges, c0, c1, t0, t1 = (a[keep] for a in (drawn, edges, c0, c1, t0, t1))
    pa = (1.0 - t0)[:, None] * c0 + t0[:, None] * c1
    pb = (1.0 - t1)[:, None] * c0 + t1[:, None] * c1
    size = np.array([w, h], dtype=np.float64)
    sa = (pa[:, :2] / pa[:, 3:4] + 1.0) * 0.5 * size  # window pixels, y up
    sb = (pb[:, :2] / pb[:, 3:4] + 1.0) * 0.5 * size
    da = (pa[:, 2] / pa[:, 3] + 1.0) * 0.5  # window depth
    db = (pb[:, 2] / pb[:, 3] + 1.0) * 0.5
    length = np.hypot(*(sb - sa).T)
    count = np.maximum(2, np.ceil(length / SAMPLE_SPACING_PX).astype(np.int64) + 1)
    total = int(count.sum())
    if total > MAX_SAMPLES:
        raise VectorLimitError(
            f"the drawn edges are {int(length.sum())} px long in all; a vector export samples "
            f"at most {MAX_SAMPLES * SAMPLE_SPACING_PX:.0f} px of edges (one sample every "
            f"{SAMPLE_SPACING_PX} px)"
        )
    if total == 0:
        return _no_pieces()

    # Each vertex in window coordinates (x, y in pixels, depth), for the own faces' slopes.
    with np.errstate(invalid="ignore", divide="ignore"):
        ahead = clip[:, 3] > 0.0
        ndc = clip[:, :3] / np.where(ahead, clip[:, 3], np.nan)[:, None]
    window = np.column_stack([(ndc[:, :2] + 1.0) * 0.5 * size, (ndc[:, 2] + 1.0) * 0.5])
    side, reach, rise = face_slopes(window, triangles, table.faces[drawn], edges, sa, sb, da, db)
    outline = np.isin(kinds[drawn], (SILHOUETTE, BORDER))

    # Samples, edge-major: screen position and depth are both linear in u.
    owner = np.repeat(np.arange(len(drawn)), count)
    k = np.arange(total) - (np.cumsum(count) - count)[owner]
    u = k / (count - 1).astype(np.float64)[owner]
    xy = (1.0 - u)[:, None] * sa[owner] + u[:, None] * sb[owner]
    ix = np.clip(np.floor(xy[:, 0] * (dw / w)).astype(np.int64), 0, dw - 1)
    iy = np.clip(np.floor(xy[:, 1] * (dh / h)).astype(np.int64), 0, dh - 1)
    offset = 0.5 * depth_offset
    scene = depth[iy, ix]

    centre = np.column_stack([(ix + 0.5) * (w / dw), (iy + 0.5) * (h / dh)])
    visible = centre_visible(
        centre, sa[owner], sb[owner], da[owner], db[owner],
        side[owner], reach[owner], rise[owner], scene,
    )  # fmt: skip
    if outline.any():
        d = (1.0 - u) * da[owner] + u * db[owner]
        visible |= outline[owner] & outline_visible(d, offset, depth, ix, iy)

    first = k == 0
    last = k == count[owner] - 1
    parts = [_runs(visible, True, owner, u, first, last, count, t0, t1)]
    if hidden:
        parts.append(_runs(~visible, False, owner, u, first, last, count, t0, t1))
    p_edge, p_vis, ua, ub, on_a, on_b = (np.concatenate(x) for x in zip(*parts, strict=True))
    kept = (on_a & on_b) | ((ub - ua) * length[p_edge] >= MIN_PIECE_PX)
    p_edge, p_vis, ua, ub, on_a, on_b = (a[kept] for a in (p_edge, p_vis, ua, ub, on_a, on_b))
    start = (1.0 - ua)[:, None] * sa[p_edge] + ua[:, None] * sb[p_edge]
    end = (1.0 - ub)[:, None] * sa[p_edge] + ub[:, None] * sb[p_edge]
    start[:, 1] = h - start[:, 1]  # output pixels: y down from the top
    end[:, 1] = h - end[:, 1]
    own = np.arange(len(p_edge), dtype=np.int64)
    return Pieces(
        drawn[p_edge],
        kinds[drawn[p_edge]],
        p_vis,
        start,
        end,
        np.where(on_a, edges[p_edge, 0], -1 - 2 * own).astype(np.int64),
        np.where(on_b, edges[p_edge, 1], -2 - 2 * own).astype(np.int64),
        total,
    )


def centre_visible(
    centre: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    da: np.ndarray,
    db: np.ndarray,
    side: np.ndarray,
    reach: np.ndarray,
    rise: np.ndarray,
    scene: np.ndarray,
) -> np.ndarray:
    """Test 1, per sample: its edge (window pixels ``a`` to ``b``, window depths ``da`` to
    ``db``) at the nearest point to ``centre`` (its depth pixel's centre), raised toward that
    centre by the slope of its own face on that side (``side``, ``reach``, ``rise``: per face
    of the edge, as ``face_slopes`` gives them), is not behind ``scene`` (the depth there)."""
    along = b - a
    rel = centre - a
    length2 = np.maximum(np.einsum("ij,ij->i", along, along), 1e-24)
    uc = np.clip(np.einsum("ij,ij->i", rel, along) / length2, 0.0, 1.0)
    cross = along[:, 0] * rel[:, 1] - along[:, 1] * rel[:, 0]
    out_to_c = np.abs(cross) / np.sqrt(length2)
    slope = np.zeros(len(centre))
    for j in range(2):
        mine = side[:, j] == np.sign(cross)
        toward = rise[:, j] * np.minimum(out_to_c, reach[:, j])
        slope = np.maximum(slope, np.where(mine, toward, 0.0))
    return (1.0 - uc) * da + uc * db - DEPTH_EPSILON - slope <= scene


def outline_visible(
    d: np.ndarray, offset: float, depth: np.ndarray, ix: np.ndarray, iy: np.ndarray
) -> np.ndarray:
    """Test 2, for outline samples (silhouettes, borders: the surface ends beside them): the
    sample's depth ``d``, less ``offset``, is not behind the farthest depth within one pixel of
    its depth pixel (``ix``, ``iy``), i.e. what lies behind the surface's end there."""
    return d - offset <= max_filter3(depth)[iy, ix]


def _no_pieces() -> Pieces:
    none = np.zeros(0, dtype=np.int64)
    flat = np.zeros((0, 2))
    return Pieces(none, none.astype(np.int8), none.astype(bool), flat, flat, none, none, 0)


def face_slopes(
    window: np.ndarray,
    triangles: np.ndarray,
    faces: np.ndarray,
    edges: np.ndarray,
    sa: np.ndarray,
    sb: np.ndarray,
    da: np.ndarray,
    db: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each edge's two faces (-1: none): the side of the edge its third corner projects to
    (+1, -1, 0 for none or behind the eye), its distance from the edge's line in pixels, and
    how far toward the eye the face's plane comes per pixel away from the line (window depth,
    >= 0; 0 where it recedes). Window depth is affine in screen x, y over a triangle, so the
    line's depth is (1 - u) d_a + u d_b at screen parameter u."""
    along = sb - sa
    length2 = np.maximum(np.einsum("ij,ij->i", along, along), 1e-24)
    side = np.zeros(faces.shape)
    reach = np.ones(faces.shape)
    rise = np.zeros(faces.shape)
    for j in range(2):
        f = faces[:, j]
        tri = triangles[np.maximum(f, 0)]
        third = np.where(
            (tri[:, 0] != edges[:, 0]) & (tri[:, 0] != edges[:, 1]),
            tri[:, 0],
            np.where((tri[:, 1] != edges[:, 0]) & (tri[:, 1] != edges[:, 1]), tri[:, 1], tri[:, 2]),
        )
        o = window[third]
        rel = o[:, :2] - sa
        cross = along[:, 0] * rel[:, 1] - along[:, 1] * rel[:, 0]
        lam = np.einsum("ij,ij->i", rel, along) / length2
        h = np.abs(cross) / np.sqrt(length2)
        drop = (1.0 - lam) * da + lam * db - o[:, 2]  # > 0: the corner is nearer the eye
        ok = (f >= 0) & np.isfinite(o).all(axis=1) & (h > 1e-9)
        side[:, j] = np.where(ok, np.sign(cross), 0.0)
        reach[:, j] = np.where(ok, h, 1.0)
        rise[:, j] = np.where(ok, np.maximum(drop, 0.0) / np.where(ok, h, 1.0), 0.0)
    return side, reach, rise


def max_filter3(depth: np.ndarray) -> np.ndarray:
    """The largest depth in each pixel's 3x3 neighbourhood (edges clamped)."""
    padded = np.pad(depth, 1, mode="edge")
    rows = np.maximum(np.maximum(padded[:-2], padded[1:-1]), padded[2:])
    return np.maximum(np.maximum(rows[:, :-2], rows[:, 1:-1]), rows[:, 2:])


def _runs(
    flag: np.ndarray,
    visible: bool,
    owner: np.ndarray,
    u: np.ndarray,
    first: np.ndarray,
    last: np.ndarray,
    count: np.ndarray,
    t0: np.ndarray,
    t1: np.ndarray,
) -> tuple[np.ndarray, ...]:
    """Runs of ``flag`` within each edge's samples, as pieces: (edge row, visible, u range,
    whether each end is the edge's own end at a vertex)."""
    prev = np.empty_like(flag)
    prev[0] = False
    prev[1:] = flag[:-1]
    prev[first] = False
    nxt = np.empty_like(flag)
    nxt[-1] = False
    nxt[:-1] = flag[1:]
    nxt[last] = False
    starts = np.flatnonzero(flag & ~prev)
    ends = np.flatnonzero(flag & ~nxt)
    edge = owner[starts]
    half = 0.5 / (count[edge] - 1)
    ua = np.where(first[starts], 0.0, np.maximum(u[starts] - half, 0.0))
    ub = np.where(last[ends], 1.0, np.minimum(u[ends] + half, 1.0))
    on_a = first[starts] & (t0[edge] == 0.0)
    on_b = last[ends] & (t1[edge] == 1.0)
    return edge, np.full(len(edge), visible), ua, ub, on_a, on_b
