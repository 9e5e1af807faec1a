"""Which render targets a preset produces, known without GL (the API validates against it)."""

from __future__ import annotations

from .. import techniques
from ..preset import Preset

BASE_TARGETS = ("final", "color", "normal", "depth")
TARGET_DESCRIPTIONS = {
    "final": "the finished image, after edge and post passes",
    "color": "the scene pass alone (the material technique)",
    "normal": "view-space normals as n * 0.5 + 0.5",
    "depth": "linear depth between the camera's near and far planes, near is black",
}


def available_targets(preset: Preset) -> list[str]:
    names = list(BASE_TARGETS)
    entries = [preset.material, *preset.edges, *preset.post]
    for entry in entries:
        for extra in techniques.get(entry.technique).targets:
            if extra not in names:
                names.append(extra)
    return names
