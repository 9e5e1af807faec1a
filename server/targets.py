"""The one place that names a frame's targets: the four base targets, then each ``edges`` and
``post`` entry's declared targets, a repeated technique's with ``-2``, ``-3``, … (``entries``).
``frame_targets`` is the API's ``?target=`` check and the page's inspector (through
``POST /api/targets``); ``server/pipeline.py``'s ``build_graph`` (the worker) reads the same
entries, and the graph refuses a technique whose passes do not make exactly what it declared.
Known without building anything: the web process imports this, not the render core.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from . import techniques
from .preset import Preset
from .render.graph import TargetInfo
from .render.plan import BASE_TARGETS
from .techniques.base import Technique

TARGET_DESCRIPTIONS = {
    "final": "the finished image, after edge and post passes",
    "color": "the scene pass alone (the material technique)",
    "normal": "view-space normals as n * 0.5 + 0.5",
    "depth": "linear depth between the camera's near and far planes, near is black",
}
assert tuple(TARGET_DESCRIPTIONS) == BASE_TARGETS

LISTS = (("edges", "edge pass"), ("post", "post pass"))


@dataclass(frozen=True)
class Entry:
    """One edge or post entry of a preset, with the names its targets get."""

    technique: Technique
    params: Any
    suffix: str  # '' for the first entry of a technique, '-2', '-3', … for later ones
    title: str  # where it is, for the inspector: "from post pass 2 (Sepia tone)"

    def targets(self) -> tuple[str, ...]:
        return tuple(t + self.suffix for t in self.technique.target_names(self.params))


def entries(preset: Preset) -> list[Entry]:
    seen: dict[str, int] = {}
    out = []
    for key, noun in LISTS:
        for i, entry in enumerate(getattr(preset, key)):
            tech = techniques.get(entry.technique)
            seen[tech.name] = seen.get(tech.name, 0) + 1
            suffix = "" if seen[tech.name] == 1 else f"-{seen[tech.name]}"
            out.append(Entry(tech, entry.params, suffix, f"from {noun} {i + 1} ({tech.title})"))
    return out


def frame_targets(preset: Preset) -> list[TargetInfo]:
    """Every target the preset's passes produce, known without building them."""
    out = [TargetInfo(name, text) for name, text in TARGET_DESCRIPTIONS.items()]
    material = techniques.get(preset.material.technique)
    for name in material.target_names(preset.material.params):  # views a material adds
        out.append(TargetInfo(name, f"from the material ({material.title})"))
    for entry in entries(preset):
        for name in entry.targets():
            if all(t.name != name for t in out):
                out.append(TargetInfo(name, entry.title))
    return out


def available_targets(preset: Preset) -> list[str]:
    return [t.name for t in frame_targets(preset)]


__all__ = ["TARGET_DESCRIPTIONS", "Entry", "available_targets", "entries", "frame_targets"]
