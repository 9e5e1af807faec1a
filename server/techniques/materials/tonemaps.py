"""Generated X-toon tone maps: 2D lookups indexed by (tone, detail).

Axis convention (read a tone map like a plot):
- x, left to right: the tone, ``max(0, n·l)`` of the key light, 0 (unlit) to 1 (facing it);
- y, bottom to top: the tone detail D, 0 (least detail: silhouettes in the rim modes, far away
  in the depth mode) to 1 (full detail).

Texture rows are stored bottom row first (row 0 is D = 0), as GL's t axis runs; a user's PNG is
flipped on load so that its picture reads the same way. Each texel holds the map at its centre,
((i + 0.5) / W, (j + 0.5) / H).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from ...schema_types import rgb

if TYPE_CHECKING:  # imported where data is built, in the worker (techniques/__init__.py)
    import numpy as np

TONEMAP_WIDTH = 256
TONEMAP_HEIGHT = 128


def _c(hex_color: str) -> np.ndarray:
    import numpy as np

    return np.array(rgb(hex_color), dtype=np.float64)


def _bands(x: np.ndarray, edges: list[float], colors: list[str]) -> np.ndarray:
    """Toon bands along x: colors[k] where edges[k-1] <= x < edges[k]."""
    import numpy as np

    index = np.searchsorted(np.asarray(edges), x, side="right")
    return np.stack([_c(c) for c in colors])[index]


def _mix(a: np.ndarray, b: np.ndarray, t: np.ndarray | float) -> np.ndarray:
    import numpy as np

    t = np.asarray(t, dtype=np.float64)
    return a + (b - a) * (t[..., None] if t.ndim else t)


def rim_light(x: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Three warm toon bands; near the silhouette (D < 0.3) a pale rim on every band."""
    import numpy as np

    base = _bands(x, [0.3, 0.8], ["#6e3524", "#d9743a", "#f7b26a"])
    rim = _mix(base, _c("#fff1d6"), 0.8)
    return np.where((d < 0.3)[..., None], rim, base)


def backlight(x: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Cool toon bands; a saturated red-orange backlight wraps the silhouette on the unlit
    side (D < 0.45 (1 - x)), vanishing toward the light, as in the paper's car figure."""
    import numpy as np

    base = _bands(x, [0.3, 0.75], ["#27344f", "#5a7aa8", "#a9c3e0"])
    lit_from_behind = d < 0.45 * (1.0 - x)
    return np.where(lit_from_behind[..., None], _c("#ff5a2a"), base)


def highlight(x: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Green toon bands with a white highlight where D >= 0.8 on the lit side (x > 0.15); meant
    for the highlight D mode, D = max(0, r·v)^s, whose D is near 1 only around the mirror
    direction, and a soft halo band for 0.6 <= D < 0.8."""
    import numpy as np

    base = _bands(x, [0.3, 0.7], ["#1f4a33", "#3f9466", "#8ad0a0"])
    lit = (x > 0.15)[..., None]
    halo = _mix(base, _c("#ffffff"), 0.45)
    out = np.where(lit & (d >= 0.6)[..., None], halo, base)
    return np.where(lit & (d >= 0.8)[..., None], _c("#ffffff"), out)


def aerial(x: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Aerial perspective for the depth mode: vivid bands near (D = 1) fade smoothly into a
    pale blue haze far away (D = 0), losing contrast on the way."""
    base = _bands(x, [0.3, 0.75], ["#5b2a4a", "#c0506a", "#f2a07a"])
    flat = _mix(_c("#c0506a"), base, d)  # contrast falls with distance
    return _mix(_c("#a8bde0"), flat, 0.1 + 0.9 * d)


def abstraction(x: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Level of abstraction for the depth mode: near (D = 1) five brown-to-gold tones, merging
    into one flat mid tone far away: 1 + floor(5 D) bands, and their contrast falls in the
    same steps (levels / 5), so every depth range reads as crisp toon bands."""
    import numpy as np

    levels = 1 + np.floor(5.0 * np.clip(d, 0.0, 0.9999))
    step = np.clip(np.floor(x * levels) / np.maximum(levels - 1, 1), 0.0, 1.0)
    mid = 0.55
    q = np.where(levels > 1, mid + (step - mid) * levels / 5.0, mid)
    return _mix(_c("#4a3020"), _c("#f6d48a"), q)


TONEMAPS: dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    "rim_light": rim_light,
    "backlight": backlight,
    "highlight": highlight,
    "aerial": aerial,
    "abstraction": abstraction,
}


def tonemap_data(name: str) -> np.ndarray:
    """(H, W, 3) uint8 texture data of a generated tone map, row 0 = D 0."""
    import numpy as np

    x = (np.arange(TONEMAP_WIDTH) + 0.5) / TONEMAP_WIDTH
    d = (np.arange(TONEMAP_HEIGHT) + 0.5) / TONEMAP_HEIGHT
    xx, dd = np.meshgrid(x, d)
    values = TONEMAPS[name](xx, dd)
    return np.clip(np.round(values * 255.0), 0, 255).astype(np.uint8)
