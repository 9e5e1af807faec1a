"""What a technique asks the render core to draw, as plain data (no GL here).

Techniques return these; the worker's executor turns them into GL objects, cached by content
hash, so a parameter that is only a uniform never recompiles or re-uploads anything.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

Filter = Literal["nearest", "linear"]
Wrap = Literal["clamp", "repeat"]
UniformValue = float | int | bool | tuple[float, ...] | list[tuple[float, ...]]


@dataclass(frozen=True)
class ProgramSpec:
    """A program by its stage files (paths under shaders/) and injected defines."""

    vertex: str
    fragment: str
    geometry: str | None = None
    defines: tuple[tuple[str, str], ...] = ()

    def files(self) -> list[str]:
        return [p for p in (self.vertex, self.geometry, self.fragment) if p]


@dataclass(frozen=True)
class TextureSpec:
    """Texture content: (H, W, C) uint8 with C in 1..4; a 1D ramp is (1, W, C)."""

    data: np.ndarray
    filter: Filter = "nearest"
    wrap: Wrap = "clamp"
    _digest: list[str] = field(default_factory=list, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.data.dtype != np.uint8 or self.data.ndim != 3 or not 1 <= self.data.shape[2] <= 4:
            raise ValueError(f"texture data must be (H, W, 1..4) uint8, got {self.data.shape}")

    def digest(self) -> str:
        if not self._digest:
            h = hashlib.sha256(np.ascontiguousarray(self.data).tobytes())
            h.update(f"{self.data.shape}{self.filter}{self.wrap}".encode())
            self._digest.append(h.hexdigest()[:32])
        return self._digest[0]


@dataclass
class MaterialPlan:
    """The scene pass of a material technique: its program, uniforms and textures."""

    program: ProgramSpec
    uniforms: dict[str, UniformValue] = field(default_factory=dict)
    textures: dict[str, TextureSpec] = field(default_factory=dict)


def ramp_texture(colors: np.ndarray, filter: Filter = "nearest") -> TextureSpec:
    """A 1D ramp texture from (W, 3|4) colours in 0..1."""
    data = np.clip(np.round(np.asarray(colors, dtype=np.float64) * 255.0), 0, 255)
    return TextureSpec(data.astype(np.uint8)[None, :, :], filter=filter)
