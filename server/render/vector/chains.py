"""Strokes, not segments: straight pieces of one class joined end to end into polylines at the
mesh vertices they share, then simplified.

At a vertex where exactly two pieces meet they always join (a cube's outline runs round its
corners as one closed path); where three or more meet, the pairs that continue straightest
join first and an odd one out ends there. A chain that comes back to its start is closed. Ends
that are not at a vertex (where an edge goes hidden, or leaves the image) join nothing.

Simplification is Douglas-Peucker (shapely) within ``TOLERANCE_PX``, under half a pixel, so a
silhouette over a finely tessellated curve keeps its shape with far fewer points.
"""

from __future__ import annotations

import numpy as np

TOLERANCE_PX = 0.25


def chain(
    start_node: np.ndarray,
    end_node: np.ndarray,
    start: np.ndarray,
    end: np.ndarray,
    shift: np.ndarray | None = None,
) -> tuple[list[np.ndarray], list[bool]]:
    """Polylines ((N, 2) arrays) through the pieces, and whether each is closed (its last
    point, equal to the first, is then left out).

    ``shift``: (P, 2) a vector to move each piece by (a silhouette's half width outward);
    where two pieces join, the joint moves so that both stay at their distance (a mitre,
    at most twice as far)."""
    n = len(start_node)
    if n == 0:
        return [], []
    # End 2i is piece i's start, 2i + 1 its end.
    node = np.empty(2 * n, dtype=np.int64)
    node[0::2], node[1::2] = start_node, end_node
    xy = np.empty((2 * n, 2))
    xy[0::2], xy[1::2] = start, end
    link = _links(node, xy)
    order = _walk(link.tolist(), n)
    if shift is not None:
        xy = xy + _joint_shifts(np.asarray(shift, dtype=np.float64), link)
    return _polylines(order, xy)


def _joint_shifts(shift: np.ndarray, link: np.ndarray) -> np.ndarray:
    """Per end: its piece's shift, or where it joins another piece the mitre of both."""
    own = np.repeat(shift, 2, axis=0)
    other = np.where((link >= 0)[:, None], shift[np.maximum(link, 0) >> 1], own)
    total = own + other
    r2 = np.einsum("ij,ij->i", own, own)
    cos_r2 = np.einsum("ij,ij->i", own, other)
    # m = (a + b) r² / (r² + a·b) keeps distance r from both pieces' lines.
    scale = np.divide(r2, r2 + cos_r2, out=np.full(len(r2), 0.5), where=r2 + cos_r2 > 1e-12)
    mitre = total * scale[:, None]
    limit = 2.0 * np.sqrt(r2)
    length = np.hypot(mitre[:, 0], mitre[:, 1])
    too_far = length > limit
    mitre[too_far] *= (limit[too_far] / length[too_far])[:, None]
    return mitre


def _links(node: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """For each end, the end it joins at its vertex, or -1."""
    link = np.full(len(node), -1, dtype=np.int64)
    order = np.argsort(node, kind="stable")
    sorted_node = node[order]
    starts = np.flatnonzero(np.r_[True, sorted_node[1:] != sorted_node[:-1]])
    sizes = np.diff(np.r_[starts, len(order)])
    pair = starts[sizes == 2]
    a, b = order[pair], order[pair + 1]
    link[a], link[b] = b, a
    for size in np.unique(sizes[sizes > 2]).tolist():
        first = starts[sizes == size]
        _join_straightest(order[first[:, None] + np.arange(size)], xy, link)
    return link


def _join_straightest(ends: np.ndarray, xy: np.ndarray, link: np.ndarray) -> None:
    """Pair the ends meeting at each of G vertices, ``ends`` (G, k): at each vertex the
    straightest continuation first, then the next among the ends left. All G vertices at once,
    one step per pair of ends (k(k-1)/2 steps, not a loop over the vertices)."""
    g, k = ends.shape
    out = xy[ends ^ 1] - xy[ends]  # each piece's direction away from its vertex, (G, k, 2)
    norm = np.hypot(out[..., 0], out[..., 1])
    out = out / np.where(norm > 0, norm, 1.0)[..., None]
    score = np.einsum("gid,gjd->gij", out, out)  # -1: leaving in opposite directions
    i, j = np.triu_indices(k, 1)
    best = np.argsort(score[:, i, j], axis=1, kind="stable")  # (G, pairs), straightest first
    taken = np.zeros((g, k), dtype=bool)
    rows = np.arange(g)
    for step in range(len(i)):
        a, b = i[best[:, step]], j[best[:, step]]
        free = ~taken[rows, a] & ~taken[rows, b]
        r, a, b = rows[free], a[free], b[free]
        taken[r, a] = taken[r, b] = True
        link[ends[r, a]], link[ends[r, b]] = ends[r, b], ends[r, a]


def _walk(link: list[int], n: int) -> list[tuple[list[int], bool]]:
    """Each chain as the ends its points lie at, in order, and whether it closes."""
    visited = [False] * n
    chains: list[tuple[list[int], bool]] = []

    def follow(e0: int) -> tuple[list[int], bool]:
        ends, e = [e0], e0
        while True:
            visited[e >> 1] = True
            other = e ^ 1
            ends.append(other)
            nxt = link[other]
            if nxt < 0:
                return ends, False
            if nxt == e0:
                return ends[:-1], True
            if visited[nxt >> 1]:
                return ends, False
            e = nxt

    for e in range(2 * n):  # open chains first, from their free ends
        if link[e] < 0 and not visited[e >> 1]:
            chains.append(follow(e))
    for p in range(n):  # what is left is loops
        if not visited[p]:
            chains.append(follow(2 * p))
    return chains


def _polylines(
    chains: list[tuple[list[int], bool]], xy: np.ndarray
) -> tuple[list[np.ndarray], list[bool]]:
    """Simplified point lists (closed ones repeat their first point for shapely, then lose
    it again)."""
    index: list[int] = []
    lengths: list[int] = []
    closed: list[bool] = []
    for ends, is_closed in chains:
        index.extend(ends)
        if is_closed:
            index.append(ends[0])
        lengths.append(len(ends) + int(is_closed))
        closed.append(is_closed)
    coords = xy[np.asarray(index, dtype=np.int64)]
    ids = np.repeat(np.arange(len(lengths)), lengths)
    import shapely  # here: only a vector export needs it, not every worker's start

    lines = shapely.linestrings(coords, indices=ids)
    simple = shapely.simplify(lines, TOLERANCE_PX, preserve_topology=False)
    points, owner = shapely.get_coordinates(simple, return_index=True)
    cuts = np.searchsorted(owner, np.arange(1, len(lengths)))
    paths: list[np.ndarray] = []
    flags: list[bool] = []
    for pts, is_closed in zip(np.split(points, cuts), closed, strict=True):
        if is_closed and len(pts) > 1:
            pts = pts[:-1]
        if len(pts) >= 2 and np.ptp(pts, axis=0).max() > 0:
            paths.append(pts)
            flags.append(is_closed and len(pts) >= 3)
    return paths, flags
