"""The reference scene both benchmarks measure: the default preset (two-tone cel,
cel-two-tone-teapot, 512x512, 4x MSAA) with the teapot at detail 32: 65,280 triangles."""

from __future__ import annotations

import json
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
NAME = "bench-reference"


def reference_preset(samples: int | None = None) -> dict:
    data = json.loads((REPO / "presets" / "cel-two-tone-teapot.json").read_text())
    data["name"] = NAME
    data["description"] = "benchmark reference: two-tone cel, 512x512, teapot detail 32"
    data["size"] = [512, 512]
    data["scene"]["mesh"]["detail"] = 32
    if samples is not None:
        data["samples"] = samples
    return data
