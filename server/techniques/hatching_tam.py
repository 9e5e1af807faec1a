"""The tonal art map (TAM) of the hatching technique, built in numpy from its parameters.

Praun, Hoppe, Webb and Finkelstein, "Real-Time Hatching" (SIGGRAPH 2001), section 3: a TAM is
one hatch image per tone, each with its own mipmap levels, built so that

- *tone nesting*: every stroke of a tone is in every darker tone (a darker image is the
  lighter one plus strokes), and
- *resolution nesting*: a stroke of a level is in every finer level of its tone, drawn there
  with the same width *in texels* (so thinner relative to the tile): on screen a stroke keeps
  its width and the strokes their spacing whatever mip level the distance picks.

Strokes are added tone by tone (lightest first) and, within a tone, level by level (coarsest
first) until that level's mean ink reaches the tone's target; each stroke is the best of a few
random candidates by Praun's measure: the ink it adds over all the levels it is drawn into,
divided by the ink it would add on blank paper (candidates that fall on paper win, which spaces
strokes evenly). Each stroke's tone value (the continuous darkness at which it appears: at
each level, where that level's ink stands within the tone once the stroke is in) gives Webb et
al.'s threshold images ("Fine Tone Control in Hardware Hatching", NPAR 2002): a texel holds
the least value of the strokes covering it, so one texture thresholded per pixel at the
darkness gives every tone, crisp, with the same nesting.

A stroke is a segment on the torus (the tile repeats) of a given length (a fraction of the tile)
and width (texels), with antialiased edges: coverage ``clamp(w/2 + 1/2 - d, 0, 1)`` at a texel
centre ``d`` texels from the segment. The RNG is seeded from the parameters: the same
parameters give the same bytes (cached in the worker by ``hatching.tam_textures``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

# More candidates space strokes more evenly and cost build time linearly (Praun uses a few).
CANDIDATES = 8
# A tone's level stops gaining strokes here even below its target (a darkest tone near 1 would
# otherwise take ever more strokes for the last specks of paper).
MAX_STROKES_PER_LEVEL = 4000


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

    def targets(self) -> list[float]:
        """Mean ink of tone k = 1..tones (tone 0 is blank paper): evenly spaced up to darkest."""
        return [self.darkest * k / self.tones for k in range(1, self.tones + 1)]


@dataclass(frozen=True)
class Tam:
    """ink[level]: (tones, S, S) float32 in 0..1 (the blend images, tone k - 1 at index k - 1);
    threshold[level]: (S, S) float32, the darkness in (0, 1] at which the texel is first inked
    (coverage at least 1/2), 2.0 where it never is; strokes: how many, per tone."""

    spec: TamSpec
    ink: tuple[np.ndarray, ...]
    threshold: tuple[np.ndarray, ...]
    strokes: tuple[int, ...]


def _stroke_pixels(
    p0: tuple[float, float], p1: tuple[float, float], width: float, size: int
) -> tuple[np.ndarray, np.ndarray]:
    """Texels (flat indices into an S x S image, wrapped) a stroke covers and their coverage.

    Walks the stroke's major axis texel by texel and, at each, only the band of rows (or
    columns) within reach of the segment, so the cost is its length times its width."""
    import numpy as np

    (x0, y0), (x1, y1) = p0, p1
    dx, dy = x1 - x0, y1 - y0
    swap = abs(dy) > abs(dx)
    if swap:  # walk y
        x0, y0, x1, y1, dx, dy = y0, x0, y1, x1, dy, dx
    if dx < 0:
        x0, y0, x1, y1, dx, dy = x1, y1, x0, y0, -dx, -dy
    reach = width / 2 + 0.5
    slope = dy / dx if dx else 0.0
    band = int(math.ceil(reach * math.sqrt(1 + slope * slope))) + 1
    xs = np.arange(math.floor(x0 - reach), math.ceil(x1 + reach) + 1)
    yc = y0 + (np.clip(xs + 0.5, x0, x1) - x0) * slope
    ys = np.floor(yc)[:, None] + np.arange(-band, band + 1)[None, :]
    cx = np.broadcast_to(xs[:, None] + 0.5, ys.shape)
    cy = ys + 0.5
    # Distance from each texel centre to the segment.
    length2 = dx * dx + dy * dy
    t = np.clip(((cx - x0) * dx + (cy - y0) * dy) / max(length2, 1e-12), 0.0, 1.0)
    d = np.hypot(cx - (x0 + t * dx), cy - (y0 + t * dy))
    cov = np.clip(reach - d, 0.0, 1.0)
    keep = cov > 0
    ix = np.broadcast_to(xs[:, None], ys.shape)[keep].astype(np.int64) % size
    iy = ys[keep].astype(np.int64) % size
    if swap:
        ix, iy = iy, ix
    flat = iy * size + ix
    cov = cov[keep]
    # A long stroke on a small tile may wrap onto itself: keep each texel's largest coverage.
    order = np.lexsort((-cov, flat))
    flat, cov = flat[order], cov[order]
    first = np.ones(len(flat), dtype=bool)
    first[1:] = flat[1:] != flat[:-1]
    return flat[first], cov[first].astype(np.float32)


def build_tam(spec: TamSpec) -> Tam:
    import numpy as np

    if spec.size & (spec.size - 1) or spec.size >> (spec.levels - 1) < 4:
        raise ValueError("TAM size must be a power of two of at least 4 texels at its last level")
    rng = np.random.default_rng([spec.seed, spec.tones, spec.size, spec.levels])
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
            for _ in range(MAX_STROKES_PER_LEVEL):
                if float(canvas[level].mean()) >= target:
                    break
                best, best_score = None, -1.0
                for _ in range(CANDIDATES):
                    cx, cy = rng.random(2)
                    length = rng.uniform(spec.length_min, spec.length_max)
                    a = math.radians(base + rng.uniform(-spec.jitter, spec.jitter))
                    ux, uy = math.cos(a) * length / 2, math.sin(a) * length / 2
                    drawn = []
                    gain = total = 0.0
                    for lv in finer:
                        s = sizes[lv]
                        flat, cov = _stroke_pixels(
                            ((cx - ux) * s, (cy - uy) * s),
                            ((cx + ux) * s, (cy + uy) * s),
                            spec.width,
                            s,
                        )
                        gain += float(np.maximum(cov - canvas[lv][flat], 0.0).sum())
                        total += float(cov.sum())
                        drawn.append((flat, cov, lv))
                    score = gain / max(total, 1e-9)
                    if score > best_score:
                        best, best_score = drawn, score
                assert best is not None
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


__all__ = ["Tam", "TamSpec", "build_tam"]
