"""Golden-image regression: render every preset, compare with its golden, report.

Tolerance (documented in tests/golden/README.md): a pixel differs when any channel differs by
more than CHANNEL_THRESHOLD (of 255); a preset fails when more than MAX_DIFF_FRACTION of its
pixels differ. Goldens are made only by ``toonlab regress --update``; a missing golden fails.
"""

from __future__ import annotations

import json
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .golden_files import RENDERERS_FILE, golden_path
from .preset import Preset
from .render.png import decode_png, encode_png

CHANNEL_THRESHOLD = 8
MAX_DIFF_FRACTION = 0.005


@dataclass
class Comparison:
    differing: int
    total: int
    max_channel_diff: int
    diff_image: np.ndarray

    @property
    def fraction(self) -> float:
        return self.differing / self.total if self.total else 0.0

    def passed(self, max_fraction: float = MAX_DIFF_FRACTION) -> bool:
        return self.fraction <= max_fraction


def compare(
    actual: np.ndarray, golden: np.ndarray, channel_threshold: int = CHANNEL_THRESHOLD
) -> Comparison:
    """Per-pixel comparison of two (H, W, 3) uint8 images of the same size."""
    if actual.shape != golden.shape:
        h, w = actual.shape[:2]
        return Comparison(h * w, h * w, 255, np.full_like(actual, 255))
    delta = np.abs(actual.astype(np.int16) - golden.astype(np.int16))
    worst = delta.max(axis=2)
    mask = worst > channel_threshold
    # Differing pixels in red over a dimmed copy of the golden.
    diff = (golden // 3).astype(np.uint8)
    diff[mask] = (255, 0, 0)
    return Comparison(int(mask.sum()), int(mask.size), int(worst.max(initial=0)), diff)


@dataclass
class Outcome:
    name: str
    status: str  # passed, failed, missing, error, updated
    message: str
    seconds: float
    fraction: float = 0.0
    golden_renderer: str | None = None
    max_channel_diff: int | None = None  # the largest difference on any channel, 0..255
    node: str = ""  # the machine that rendered it (a Ray node, on that backend)
    renderer: str = ""  # GL_RENDERER | version that rendered it


RenderFn = Callable[[Preset], bytes]


class Regression:
    def __init__(self, golden_dir: Path, report_dir: Path, renderer: str) -> None:
        self.golden_dir = golden_dir
        self.report_dir = report_dir
        self.renderer = renderer  # GL_RENDERER + version of the machine running now
        self.renderers_path = golden_dir / RENDERERS_FILE
        self.renderers: dict[str, str] = (
            json.loads(self.renderers_path.read_text()) if self.renderers_path.is_file() else {}
        )

    def golden_path(self, name: str) -> Path:
        return golden_path(self.golden_dir, name)

    def check(
        self, preset: Preset, render: RenderFn, update: bool = False, made: Any = None
    ) -> Outcome:
        """Render and compare one preset. ``made`` is the batch Result when the render was done
        ahead (server/batch): its node, renderer and time go into the outcome."""
        outcome = self._check(preset, render, update, made.renderer if made else self.renderer)
        if made is not None:
            outcome.node, outcome.renderer, outcome.seconds = made.node, made.renderer, made.seconds
        else:
            outcome.renderer = self.renderer
        return outcome

    def _check(self, preset: Preset, render: RenderFn, update: bool, renderer: str) -> Outcome:
        start = time.perf_counter()
        made_by = self.renderers.get(preset.name)
        try:
            png = render(preset)
        except Exception as exc:  # a render failure is a failed case, not a crash
            return Outcome(preset.name, "error", str(exc), time.perf_counter() - start)
        elapsed = time.perf_counter() - start
        golden_file = self.golden_path(preset.name)
        if update:
            self.golden_dir.mkdir(parents=True, exist_ok=True)
            golden_file.write_bytes(png)
            self.renderers[preset.name] = renderer
            self.renderers_path.write_text(json.dumps(self.renderers, indent=2, sort_keys=True))
            return Outcome(preset.name, "updated", "golden written", elapsed, 0.0, renderer)
        if not golden_file.is_file():
            self._write_report(preset.name, png, None)
            return Outcome(
                preset.name,
                "missing",
                f"no golden {golden_file.name}; run `toonlab regress --update` on purpose",
                elapsed,
            )
        actual = decode_png(png)
        result = compare(actual, decode_png(golden_file.read_bytes()))
        if result.passed():
            return Outcome(
                preset.name,
                "passed",
                f"{result.fraction:.3%} of pixels differ "
                f"(max channel diff {result.max_channel_diff})",
                elapsed,
                result.fraction,
                made_by,
                result.max_channel_diff,
            )
        self._write_report(preset.name, png, result.diff_image)
        return Outcome(
            preset.name,
            "failed",
            f"{result.fraction:.3%} of pixels differ by more than {CHANNEL_THRESHOLD}/255 "
            f"(allowed {MAX_DIFF_FRACTION:.2%}); see {self.report_dir}/{preset.name}.*.png",
            elapsed,
            result.fraction,
            made_by,
            result.max_channel_diff,
        )

    def _write_report(self, name: str, png: bytes, diff: np.ndarray | None) -> None:
        self.report_dir.mkdir(parents=True, exist_ok=True)
        (self.report_dir / f"{name}.actual.png").write_bytes(png)
        if diff is not None:
            (self.report_dir / f"{name}.diff.png").write_bytes(encode_png(diff))


def write_junit(outcomes: list[Outcome], path: Path) -> None:
    failures = sum(o.status in ("failed", "missing") for o in outcomes)
    errors = sum(o.status == "error" for o in outcomes)
    suite = ET.Element(
        "testsuite",
        name="toonlab.regress",
        tests=str(len(outcomes)),
        failures=str(failures),
        errors=str(errors),
        time=f"{sum(o.seconds for o in outcomes):.3f}",
    )
    for o in outcomes:
        case = ET.SubElement(
            suite, "testcase", classname="presets", name=o.name, time=f"{o.seconds:.3f}"
        )
        # Which machine and renderer made the image: where a cluster's failure comes from.
        props = ET.SubElement(case, "properties")
        ET.SubElement(props, "property", name="node", value=o.node)
        ET.SubElement(props, "property", name="renderer", value=o.renderer)
        if o.status in ("failed", "missing"):
            ET.SubElement(case, "failure", message=o.message)
        elif o.status == "error":
            ET.SubElement(case, "error", message=o.message)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def write_json(outcomes: list[Outcome], renderer: str, path: Path) -> None:
    """Every preset's outcome, for the record (e.g. the GPU check: how far goldens carry)."""
    record = {
        "renderer": renderer,
        "tolerance": {"channel": CHANNEL_THRESHOLD, "max_fraction": MAX_DIFF_FRACTION},
        "presets": [
            {
                "name": o.name,
                "status": o.status,
                "fraction_differing": o.fraction,
                "max_channel_diff": o.max_channel_diff,
                "golden_renderer": o.golden_renderer,
                "node": o.node,
                "renderer": o.renderer,
                "seconds": round(o.seconds, 3),
                "message": o.message,
            }
            for o in outcomes
        ],
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=2))
