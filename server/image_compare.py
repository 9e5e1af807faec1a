"""The regression's image comparison: tolerant of where a renderer puts an edge, strict about
what a person sees (the figures behind every number are in bench/README.md).

Two images of the same size are compared by three detectors, each for one kind of change:

- **Structure** (rendiff's shift-tolerant rule, with its authors' blend extension): a pixel of
  A is as far from B as its colour is from the per-channel range of B's 3x3 neighbourhood (0
  when it lies within it: an edge a pixel away, or an antialiased blend of the colours there),
  and the same with A and B swapped; the larger is the pixel's distance. A pixel *differs* when
  its distance passes ``channel`` (of 255). The comparison fails when more than
  ``max_fraction`` of the pixels differ, or when the differing pixels form one 8-connected
  cluster of more than ``max_cluster`` pixels: a line class gone, a band boundary moved, a
  colour changed is a long connected run however few pixels of the frame it is; a renderer's
  rounding is scattered specks.
- **Ink and tone mass** (a low-pass of the signed difference): a line one pixel wider, or an
  effect's amount changed, passes the shift rule pixel by pixel but moves the local mean the
  same way all along; a line placed a pixel apart moves it one way in one place and back in the
  next. The difference A - B, blurred by a Gaussian of ``sigma`` px, fails where its largest
  channel passes ``lowpass_peak`` anywhere, or ``lowpass_level`` over more than
  ``lowpass_area`` of the frame.

Numpy only: it runs in the batch process (``toonlab regress``), never in the web process.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

import numpy as np

# The tolerances that count (levels of 255, pixels): a preset's own value is a whole number.
WHOLE_NUMBERS = frozenset({"channel", "max_cluster"})


@dataclass(frozen=True)
class Tolerance:
    channel: int = 8  # a pixel differs when its shift-tolerant distance passes this (of 255)
    max_fraction: float = 0.005  # of the frame's pixels that may differ
    max_cluster: int = 96  # pixels in one 8-connected cluster (softpipe: 56 at most, all presets)
    sigma: float = 3.0  # px, the low-pass of the signed difference
    lowpass_peak: float = 30.0  # levels of 255, anywhere
    lowpass_level: float = 4.0  # levels of 255 ...
    lowpass_area: float = 0.04  # ... over at most this fraction of the frame

    def with_overrides(self, overrides: dict[str, Any]) -> Tolerance:
        """This tolerance with a preset's own values (its ``NAME.tolerance.json``); an unknown
        name or a value of the wrong kind is a ValueError naming it."""
        known = {f.name: f.type for f in fields(self)}
        values: dict[str, Any] = {}
        for key, value in overrides.items():
            if key not in known:
                raise ValueError(f"unknown tolerance {key!r} (known: {', '.join(known)})")
            if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
                raise ValueError(f"tolerance {key} must be a number >= 0, not {value!r}")
            if not math.isfinite(value):  # json reads NaN and Infinity; NaN passes everything
                raise ValueError(f"tolerance {key} must be a finite number, not {value!r}")
            if key in WHOLE_NUMBERS:
                if value != int(value):  # 10.0 is 10; 10.5 is no count of pixels or levels
                    raise ValueError(f"tolerance {key} must be a whole number, not {value!r}")
                values[key] = int(value)
            else:
                values[key] = float(value)
        return replace(self, **values)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


DEFAULT_TOLERANCE = Tolerance()


@dataclass
class Comparison:
    total: int
    differing: int = 0  # pixels past the shift-tolerant distance
    largest_cluster: int = 0  # pixels in its largest 8-connected cluster (-1: not counted)
    lowpass_peak: float = 0.0  # the low-passed difference's largest channel, anywhere
    lowpass_fraction: float = 0.0  # of the frame where it passes lowpass_level
    pixel_fraction: float = 0.0  # the plain per-pixel count (any channel > channel), for the record
    max_channel_diff: int = 0  # the largest plain difference on any channel, 0..255
    reasons: list[str] = field(default_factory=list)  # why it failed; empty when it passed
    diff_image: np.ndarray | None = None  # the metric's map, RGB

    @property
    def fraction(self) -> float:
        return self.differing / self.total if self.total else 0.0

    @property
    def passed(self) -> bool:
        return not self.reasons

    def figures(self) -> dict[str, Any]:
        return {
            "fraction_differing": self.fraction,
            "largest_cluster": self.largest_cluster if self.largest_cluster >= 0 else None,
            "lowpass_peak": round(self.lowpass_peak, 2),
            "lowpass_fraction": self.lowpass_fraction,
            "pixel_fraction": self.pixel_fraction,
            "max_channel_diff": self.max_channel_diff,
        }


def _neighbourhood_range(img: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per channel, the smallest and largest value over each pixel's 3x3 neighbourhood."""
    h, w = img.shape[:2]
    padded = np.pad(img, ((1, 1), (1, 1), (0, 0)), mode="edge")
    lo = img.copy()
    hi = img.copy()
    for dy in range(3):
        for dx in range(3):
            view = padded[dy : dy + h, dx : dx + w]
            np.minimum(lo, view, out=lo)
            np.maximum(hi, view, out=hi)
    return lo, hi


def _outside(a: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """How far each pixel of ``a`` lies outside [lo, hi], its largest channel."""
    return np.maximum(np.maximum(lo - a, a - hi), 0).max(axis=2)


def shift_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The shift-tolerant, blend-accepting distance of each pixel (H, W), both ways."""
    a16, b16 = a.astype(np.int16), b.astype(np.int16)
    return np.maximum(
        _outside(a16, *_neighbourhood_range(b16)), _outside(b16, *_neighbourhood_range(a16))
    )


def gaussian_blur(img: np.ndarray, sigma: float) -> np.ndarray:
    """Separable Gaussian (radius 3 sigma, edges clamped) of an (H, W, C) float image."""
    r = max(1, int(3 * sigma + 0.5))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k = (k / k.sum()).astype(np.float32)
    h, w = img.shape[:2]
    p = np.pad(img.astype(np.float32), ((r, r), (0, 0), (0, 0)), mode="edge")
    rows = sum(k[i] * p[i : i + h] for i in range(2 * r + 1))
    p = np.pad(rows, ((0, 0), (r, r), (0, 0)), mode="edge")
    return sum(k[i] * p[:, i : i + w] for i in range(2 * r + 1))


def largest_cluster(mask: np.ndarray) -> int:
    """Pixels in the largest 8-connected cluster of a boolean (H, W) mask."""
    ys, xs = np.nonzero(mask)
    n = len(ys)
    if n == 0:
        return 0
    h, w = mask.shape
    index = np.full((h + 2, w + 2), -1, np.int64)  # padded: no bounds checks
    index[ys + 1, xs + 1] = np.arange(n)
    left, right = [], []
    for dy, dx in ((0, 1), (1, -1), (1, 0), (1, 1)):
        other = index[ys + 1 + dy, xs + 1 + dx]
        keep = other >= 0
        left.append(np.nonzero(keep)[0])
        right.append(other[keep])
    i, j = np.concatenate(left), np.concatenate(right)
    labels = np.arange(n)
    while True:  # min-label propagation with pointer jumping: a few dozen rounds at most
        new = labels.copy()
        np.minimum.at(new, i, labels[j])
        np.minimum.at(new, j, labels[i])
        new = new[new]
        if np.array_equal(new, labels):
            break
        labels = new
    return int(np.bincount(labels).max())


def compare(
    actual: np.ndarray, golden: np.ndarray, tolerance: Tolerance = DEFAULT_TOLERANCE
) -> Comparison:
    """Compare two (H, W, 3) uint8 images; a size mismatch fails outright."""
    h, w = actual.shape[:2]
    if actual.shape != golden.shape:
        gh, gw = golden.shape[:2]
        return Comparison(
            h * w,
            h * w,
            pixel_fraction=1.0,
            max_channel_diff=255,
            reasons=[f"the image is {w}x{h}, its baseline {gw}x{gh}"],
            diff_image=np.full((h, w, 3), 255, np.uint8),
        )
    t = tolerance
    plain = np.abs(actual.astype(np.int16) - golden.astype(np.int16)).max(axis=2)
    distance = shift_distance(actual, golden)
    differs = distance > t.channel
    total = h * w
    result = Comparison(
        total,
        int(differs.sum()),
        pixel_fraction=float((plain > t.channel).mean()),
        max_channel_diff=int(plain.max(initial=0)),
    )
    if result.fraction > t.max_fraction:
        result.reasons.append(
            f"{result.fraction:.3%} of pixels differ beyond a pixel's shift "
            f"(allowed {t.max_fraction:.2%})"
        )
        result.largest_cluster = -1  # not counted: it failed already
    else:
        result.largest_cluster = largest_cluster(differs)
        if result.largest_cluster > t.max_cluster:
            result.reasons.append(
                f"{result.largest_cluster} differing pixels in one connected run "
                f"(allowed {t.max_cluster}): a line, band or area moved or changed"
            )
    signed = actual.astype(np.float32) - golden.astype(np.float32)
    lowpass = np.abs(gaussian_blur(signed, t.sigma)).max(axis=2)
    result.lowpass_peak = float(lowpass.max(initial=0.0))
    result.lowpass_fraction = float((lowpass > t.lowpass_level).mean())
    if result.lowpass_peak > t.lowpass_peak:
        result.reasons.append(
            f"the local mean moved by {result.lowpass_peak:.1f}/255 (allowed {t.lowpass_peak:g}): "
            "ink or tone added or taken away"
        )
    if result.lowpass_fraction > t.lowpass_area:
        result.reasons.append(
            f"the local mean moved by over {t.lowpass_level:g}/255 on "
            f"{result.lowpass_fraction:.2%} of the frame (allowed {t.lowpass_area:.1%}): "
            "a colour or an effect's strength changed"
        )
    result.diff_image = _metric_map(golden, differs, lowpass > t.lowpass_level)
    return result


def _metric_map(golden: np.ndarray, differs: np.ndarray, moved: np.ndarray) -> np.ndarray:
    """The dimmed golden; where the local mean moved, blue; differing pixels red over it."""
    out = (golden // 3).astype(np.uint8)
    out[moved] = (40, 90, 255)
    out[differs] = (255, 0, 0)
    return out
