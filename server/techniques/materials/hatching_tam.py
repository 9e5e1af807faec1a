"""The tonal art map (TAM) of the hatching technique, built in numpy from its parameters.

Praun, Hoppe, Webb and Finkelstein, "Real-Time Hatching" (SIGGRAPH 2001), section 3: a TAM is
one hatch image per tone, each with its own mipmap levels, built so that

- *tone nesting*: every stroke of a tone is in every darker tone (a darker image is the
  lighter one plus strokes), and
- *resolution nesting*: a stroke of a level is in every finer level of its tone, drawn there
  with the same width *in texels* (so thinner relative to the tile): on screen a stroke keeps
  its width and the strokes their spacing whatever mip level the distance picks.

Strokes are added tone by tone (lightest first) and, within a tone, level by level (coarsest
first) until that level's mean ink reaches the tone's target (a target the strokes cannot reach
within a budget is an error, TamUnreachable, never a tone left short); each stroke is the best
of a few random candidates by Praun's measure: the ink it adds over all the levels it is drawn
into, divided by the ink it would add on blank paper (candidates that fall on paper win, which
spaces strokes evenly). Each stroke's tone value (the continuous darkness at which it appears:
at each level, where that level's ink stands within the tone once the stroke is in) gives Webb
et al.'s threshold images ("Fine Tone Control in Hardware Hatching", NPAR 2002): a texel holds
the least value of the strokes covering it, so one texture thresholded per pixel at the darkness
gives every tone, crisp, with the same nesting.

A stroke is a segment on the torus (the tile repeats) of a given length (a fraction of the tile)
and width (texels), with antialiased edges: coverage ``clamp(w/2 + 1/2 - d, 0, 1)`` at a texel
centre ``d`` texels from the segment; or a user's stroke image laid along it (its columns
along the length, its rows across the width), nearest texel. The RNG is seeded from the
parameters: the same parameters give the same bytes (cached in the worker by
``hatching.tam_textures``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

# More candidates space strokes more evenly and cost build time linearly (Praun uses a few).
CANDIDATES = 8
# The most strokes one tone's level may take to reach its target. A level that cannot (strokes
# too thin to ink a texel fully, too short for the tile, a darkest tone near 1) is an error
# (TamUnreachable), found as soon as its progress so far, every PROGRESS_CHECK strokes, says it
# would need more (the ink a stroke adds falls as the level fills, so the linear projection
# errs on the side of going on).
MAX_STROKES_PER_LEVEL = 4000
PROGRESS_CHECK = 64
# A user's stroke image must be at least this dark on average (0 paper, 1 ink).
MIN_STROKE_INK = 0.2


@dataclass(frozen=True)
class TamSpec:
    """What a TAM is built from; hashable, the cache's key."""

    tones: int = 6
    size: int = 256  # level 0, texels (a power of two)
    levels: int = 4  # images per tone: size, size / 2, …
    width: float = 1.5  # stroke width in texels at every level
    length_min: float = 0.3  # stroke length, fraction of the tile
    length_max: float = 0.6
    angle: float = 45.0  # degrees, counter-clockwise from the tile's u axis
    jitter: float = 8.0  # degrees, uniform +-
    cross_from: int = 4  # strokes of this tone (1 = lightest) and darker go at angle + 90
    darkest: float = 0.85  # mean ink of the darkest tone
    seed: int = 1
    # A user's stroke instead of the antialiased segment: (rows, cols, ink bytes), rows across
    # the stroke's width, columns along its length, 0 paper .. 255 ink (hatching.stroke_stamp).
    stroke: tuple[int, int, bytes] | None = None

    def targets(self) -> list[float]:
        """Mean ink of tone k = 1..tones (tone 0 is blank paper): evenly spaced up to darkest."""
        return [self.darkest * k / self.tones for k in range(1, self.tones + 1)]


class TamUnreachable(ValueError):
    """A tone's target ink that its strokes cannot reach within MAX_STROKES_PER_LEVEL."""


def _unreachable(
    spec: TamSpec, tone: int, size: int, mean: float, target: float, strokes: int
) -> None:
    peak = min(1.0, spec.width / 2 + 0.5)  # the most a stroke inks a texel (at its centre)
    raise TamUnreachable(
        f"tone {tone} of {spec.tones} needs mean ink {target:.3f} (darkest {spec.darkest:.2f}) "
        f"but its {size}² level has {mean:.3f} after {strokes} strokes, too little to reach it "
        f"within {MAX_STROKES_PER_LEVEL} (a stroke inks a texel at most {peak:.2f}): lower "
        "darkest, or use wider strokes (stroke_width), longer ones (length_min) or a smaller "
        "tam_size"
    )


@dataclass(frozen=True)
class Tam:
    """ink[level]: (tones, S, S) float32 in 0..1 (the blend images, tone k - 1 at index k - 1);
    threshold[level]: (S, S) float32, the darkness in (0, 1] at which the texel is first inked
    (coverage at least 1/2), 2.0 where it never is; strokes: how many, per tone."""

    spec: TamSpec
    ink: tuple[np.ndarray, ...]
    threshold: tuple[np.ndarray, ...]
    strokes: tuple[int, ...]


def _strokes(
    p0: np.ndarray, p1: np.ndarray, width: float, size: int, stamp: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The texels of K strokes (segments p0 -> p1, (K, 2) in texels) on an S x S torus:
    (K, M, B) flat indices (wrapped) and coverage (0 where a stroke has no texel: padding).

    Each stroke is walked along its major axis texel by texel and, at each, only the band of
    rows (or columns) within reach of the segment, so the cost is length times width, and the
    K candidates of a step are one batch."""
    import numpy as np

    d = p1 - p0
    swap = np.abs(d[:, 1]) > np.abs(d[:, 0])  # walk y
    q0 = np.where(swap[:, None], p0[:, ::-1], p0)
    q1 = np.where(swap[:, None], p1[:, ::-1], p1)
    back = q1[:, 0] < q0[:, 0]
    q0, q1 = np.where(back[:, None], q1, q0), np.where(back[:, None], q0, q1)
    (x0, y0), (x1, y1) = q0.T.astype(np.float32), q1.T.astype(np.float32)
    dx, dy = x1 - x0, y1 - y0
    reach = np.float32(width / 2 + 0.5)
    slope = dy / np.maximum(dx, 1e-12)  # |slope| <= 1 on the major axis
    band = int(math.ceil(reach * math.sqrt(2.0))) + 1
    first = np.floor(x0 - reach)
    last = np.ceil(x1 + reach)
    steps = int(np.max(last - first)) + 1
    xs = first[:, None] + np.arange(steps, dtype=np.float32)[None, :]  # (K, M)
    yc = y0[:, None] + (np.clip(xs + 0.5, x0[:, None], x1[:, None]) - x0[:, None]) * slope[:, None]
    ys = np.floor(yc)[:, :, None] + np.arange(-band, band + 1, dtype=np.float32)  # (K, M, B)
    # Distance from each texel centre to its segment, in the stroke's frame (along, across).
    length = np.hypot(dx, dy)
    ux, uy = (dx / length)[:, None, None], (dy / length)[:, None, None]
    rx = (xs + 0.5 - x0[:, None])[:, :, None]
    ry = ys + 0.5 - y0[:, None, None]
    along = rx * ux + ry * uy
    across = rx * uy - ry * ux
    over = np.maximum(np.maximum(-along, along - length[:, None, None]), 0.0)
    dist = np.sqrt(across * across + over * over)
    if stamp is None:
        cov = np.clip(reach - dist, 0.0, 1.0)
    else:  # the user's stroke: its columns along the segment, its rows across its width
        rows, cols = stamp.shape
        u = along / length[:, None, None]
        v = across / np.float32(width) + 0.5
        inside = (u >= 0) & (u < 1) & (v >= 0) & (v < 1)
        r = np.clip((v * rows).astype(np.int64), 0, rows - 1)
        c = np.clip((u * cols).astype(np.int64), 0, cols - 1)
        cov = np.where(inside, stamp[r, c], np.float32(0.0))
    cov *= (xs <= last[:, None])[:, :, None]  # past a shorter stroke's end: padding
    ix = (xs.astype(np.int64) % size)[:, :, None]
    iy = ys.astype(np.int64) % size
    flat = np.where(swap[:, None, None], ix * size + iy, iy * size + ix)
    return flat, cov


def build_tam(spec: TamSpec) -> Tam:
    import numpy as np

    if spec.size & (spec.size - 1) or spec.size >> (spec.levels - 1) < 4:
        raise ValueError("TAM size must be a power of two of at least 4 texels at its last level")
    rng = np.random.default_rng([spec.seed, spec.tones, spec.size, spec.levels])
    stamp = None
    if spec.stroke is not None:
        rows, cols, ink = spec.stroke
        stamp = np.frombuffer(ink, dtype=np.uint8).reshape(rows, cols).astype(np.float32) / 255
        if stamp.mean() < MIN_STROKE_INK:  # a faint stroke would take thousands to fill a tone
            raise ValueError(
                f"the stroke image's mean ink is {stamp.mean():.2f}, under {MIN_STROKE_INK} "
                "(dark is ink, white is paper)"
            )
    sizes = [spec.size >> lv for lv in range(spec.levels)]
    canvas = [np.zeros(s * s, dtype=np.float32) for s in sizes]
    thresh = [np.full(s * s, 2.0, dtype=np.float32) for s in sizes]
    ink: list[list[np.ndarray]] = [[] for _ in sizes]
    counts: list[int] = []
    targets = spec.targets()
    for tone, target in enumerate(targets, start=1):
        base = spec.angle + (90.0 if tone >= spec.cross_from else 0.0)
        added: list[list[tuple[np.ndarray, np.ndarray, int]]] = []  # per stroke, per level
        start = [float(c.mean()) for c in canvas]
        after: list[dict[int, float]] = []  # each level's mean ink once the stroke is in
        for level in range(spec.levels - 1, -1, -1):  # coarsest first
            finer = range(level, -1, -1)
            checked = float(canvas[level].mean())
            for n in range(MAX_STROKES_PER_LEVEL + 1):
                mean = float(canvas[level].mean())
                if mean >= target:
                    break
                if n == MAX_STROKES_PER_LEVEL:
                    _unreachable(spec, tone, sizes[level], mean, target, n)
                if n and n % PROGRESS_CHECK == 0:
                    rate = (mean - checked) / PROGRESS_CHECK  # ink per stroke, lately
                    if rate <= 0 or (target - mean) / rate > MAX_STROKES_PER_LEVEL - n:
                        _unreachable(spec, tone, sizes[level], mean, target, n)
                    checked = mean
                centre = rng.random((CANDIDATES, 2))
                length = rng.uniform(spec.length_min, spec.length_max, CANDIDATES)
                turn = rng.uniform(-spec.jitter, spec.jitter, CANDIDATES)
                a = np.radians(base + turn)
                half = np.stack([np.cos(a), np.sin(a)], axis=1) * (length / 2)[:, None]
                gain = np.zeros(CANDIDATES)
                total = np.zeros(CANDIDATES)
                drawn = []
                for lv in finer:
                    sz = sizes[lv]
                    flat, cov = _strokes(
                        (centre - half) * sz, (centre + half) * sz, spec.width, sz, stamp
                    )
                    gain += np.maximum(cov - canvas[lv][flat], 0.0).sum(axis=(1, 2))
                    total += cov.sum(axis=(1, 2))
                    drawn.append((flat, cov, lv))
                k = int(np.argmax(gain / np.maximum(total, 1e-9)))
                best = []
                for flat, cov, lv in drawn:
                    keep = cov[k] > 0
                    best.append((flat[k][keep], cov[k][keep], lv))
                for flat, cov, lv in best:
                    np.maximum.at(canvas[lv], flat, cov)
                added.append(best)
                after.append({lv: float(canvas[lv].mean()) for _, _, lv in best})
        # Each stroke's darkness value at each level, in the order added: where the level's ink
        # then stands between the tone's start and end, so that the thresholded ink of every
        # level grows evenly with the darkness (a level's last stroke gets the tone's own value).
        end = [float(c.mean()) for c in canvas]
        for drawn, means in zip(added, after, strict=True):
            for flat, cov, lv in drawn:
                span = max(end[lv] - start[lv], 1e-9)
                frac = min(max((means[lv] - start[lv]) / span, 0.0), 1.0)
                value = np.float32((tone - 1 + max(frac, 1e-3)) / spec.tones)
                inked = flat[cov >= 0.5]
                np.minimum.at(thresh[lv], inked, value)
        for lv, s in enumerate(sizes):
            ink[lv].append(canvas[lv].reshape(s, s).copy())
        counts.append(len(added))
    return Tam(
        spec,
        tuple(np.stack(per) for per in ink),
        tuple(t.reshape(s, s) for t, s in zip(thresh, sizes, strict=True)),
        tuple(counts),
    )


__all__ = ["Tam", "TamSpec", "TamUnreachable", "build_tam"]
