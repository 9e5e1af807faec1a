"""Golden-image regression: render every preset, compare with its approved baselines, report.

The comparison (server/image_compare.py, documented in tests/golden/README.md) tolerates an
edge placed a pixel apart and fails a line, band, colour or effect strength that changed; a
preset passes when any of its baselines matches (its golden, or another renderer family's
``NAME@FAMILY.png``), and may carry its own tolerance with a reason (``NAME.tolerance.json``).
Baselines are written only by ``toonlab regress --update`` (``--add-baseline`` for another
family); a missing golden fails. ``compare`` below is the plain per-pixel count the report
prints beside the verdict (the page's compare view judges by ``compare_images``:
web/js/image-rule.js).
"""

from __future__ import annotations

import glob
import json
import re
import reprlib
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import StagedFiles
from .golden_files import RENDERERS_FILE, golden_path
from .golden_tolerance import (
    TOLERANCE_SUFFIX,
    GoldenFolderError,
    read_golden_json,
    read_preset_tolerance,
)
from .image_compare import DEFAULT_TOLERANCE, Tolerance
from .image_compare import compare as compare_images
from .preset import NAME_RE, Preset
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
    """The plain per-pixel count of two (H, W, 3) uint8 images of the same size (the old
    rule, for the record; regress and the page decide by ``compare_images``)."""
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
class Baseline:
    """One approved image of a preset: its golden (``NAME.png``) or another renderer family's
    (``NAME@FAMILY.png``, added by ``regress --update --add-baseline``)."""

    key: str  # its renderers.json key: NAME or NAME@FAMILY
    path: Path
    renderer: str | None  # what made it, from renderers.json


@dataclass
class Outcome:
    name: str
    status: str  # passed, failed, missing, error, slow, updated, added
    message: str
    seconds: float
    fraction: float = 0.0
    golden_renderer: str | None = None
    max_channel_diff: int | None = None  # the largest difference on any channel, 0..255
    node: str = ""  # the machine that rendered it (a Ray node, on that backend)
    renderer: str = ""  # GL_RENDERER | version that rendered it
    baseline: str = ""  # the baseline it matched (or, failing, was compared with)
    figures: dict[str, Any] = field(default_factory=dict)  # the comparison's figures
    tolerance_reason: str = ""  # why this preset has a tolerance of its own, if it has one
    reasons: list[str] = field(default_factory=list)  # each detector that failed it
    images: dict[str, str] = field(default_factory=dict)  # report files: actual, golden, diff
    baselines: list[str] = field(default_factory=list)  # every approved baseline it has


RenderFn = Callable[[Preset], bytes]
_FAMILY = re.compile(r"[a-z0-9][a-z0-9-]{0,39}")


def renderer_family(renderer: str) -> str:
    """The family a renderer's baselines go under: the first word of GL_RENDERER, lower case
    ('softpipe', 'llvmpipe', 'nvidia', 'amd', 'mesa' for Mesa's Intel names)."""
    words = re.findall(r"[a-z0-9]+", renderer.lower())
    return words[0] if words else "gpu"


def check_family(family: str) -> str | None:
    """What is wrong with a baseline family name, or None."""
    if not _FAMILY.fullmatch(family):
        return f"a baseline family is lower-case letters, digits and '-', not {family!r}"
    return None


def _short(value: object) -> str:
    return reprlib.repr(value)  # one line, and short: a message names a value, never dumps it


def read_renderers(path: Path) -> dict[str, str]:
    """``renderers.json``: each baseline's name (NAME or NAME@FAMILY) and the renderer that made
    it; {} where there is none yet. GoldenFolderError, naming the file, where it cannot be used
    (``--update`` writes it again only when it could be read)."""
    if not path.exists() and not path.is_symlink():
        return {}
    doc = read_golden_json(path, str(path))
    if not isinstance(doc, dict):
        raise GoldenFolderError(
            f"{path}: must be an object of baseline name: renderer, not a {type(doc).__name__}"
        )
    for key, value in doc.items():
        name, at, family = key.partition("@")
        if not NAME_RE.fullmatch(name) or (at and check_family(family) is not None):
            raise GoldenFolderError(
                f"{path}: {_short(key)}: not a baseline name (NAME or NAME@FAMILY, as the "
                "PNG beside it is named)"
            )
        if not isinstance(value, str):
            raise GoldenFolderError(
                f"{path}: {_short(key)}: the renderer that made it must be a string, not "
                f"{_short(value)}"
            )
    return doc


def _read_baseline(path: Path) -> tuple[bytes, np.ndarray]:
    """A baseline's file and pixels; GoldenFolderError (its name and why) where they cannot be
    read."""
    if path.is_dir():
        raise GoldenFolderError(f"{path.name}: a folder, not a PNG")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise GoldenFolderError(f"{path.name}: {exc.strerror or exc}") from None
    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        raise GoldenFolderError(f"{path.name}: not a PNG")
    try:
        return data, decode_png(data)
    except Exception:  # Pillow's error for a cut-short or corrupt file varies by where it is cut
        raise GoldenFolderError(f"{path.name}: a truncated or corrupt PNG") from None


class Regression:
    def __init__(
        self,
        golden_dir: Path,
        report_dir: Path,
        renderer: str,
        tolerance: Tolerance = DEFAULT_TOLERANCE,
    ) -> None:
        self.golden_dir = golden_dir
        self.report_dir = report_dir
        self.renderer = renderer  # GL_RENDERER + version of the machine running now
        self.tolerance = tolerance
        self.renderers_path = golden_dir / RENDERERS_FILE
        self.renderers = read_renderers(self.renderers_path)  # GoldenFolderError if broken

    def golden_path(self, name: str) -> Path:
        return golden_path(self.golden_dir, name)

    def baselines(self, name: str) -> list[Baseline]:
        """The preset's approved images: its golden first, then other families' by name."""
        found = []
        primary = self.golden_path(name)
        if primary.exists():  # a folder there too: it is reported, not taken for none
            found.append(Baseline(name, primary, self.renderers.get(name)))
        for path in sorted(self.golden_dir.glob(f"{glob.escape(name)}@*.png")):
            key = path.name[: -len(".png")]
            if check_family(key[len(name) + 1 :]) is None:
                found.append(Baseline(key, path, self.renderers.get(key)))
        return found

    def own_goldens(self, names: list[str], family: str) -> list[str]:
        """The presets among ``names`` whose golden (``NAME.png``) a renderer of ``family``
        made, by renderers.json: a baseline of that family would be a second golden of the
        same renderer, where ``--update`` is what rebaselines it."""
        made = self.renderers
        return [n for n in names if n in made and renderer_family(made[n]) == family]

    def preset_tolerance(self, name: str) -> tuple[Tolerance, str]:
        """The tolerance for this preset and why it has its own (``NAME.tolerance.json`` beside
        its golden: ``{"reason": ..., "tolerance": {field: value}}``); ValueError when the file
        is unusable."""
        found = read_preset_tolerance(self.golden_dir, name)
        if found is None:
            return self.tolerance, ""
        overrides, reason = found
        try:
            return self.tolerance.with_overrides(overrides), reason
        except ValueError as exc:
            raise ValueError(f"{name}{TOLERANCE_SUFFIX}: {exc}") from None

    def check(
        self,
        preset: Preset,
        render: RenderFn,
        update: bool = False,
        made: Any = None,
        add_baseline: str | None = None,
    ) -> Outcome:
        """Render and compare one preset. ``made`` is the batch Result when the render was done
        ahead (server/batch): its node, renderer and time go into the outcome, and a job past
        its deadline is *slow*, not failed. ``update`` rewrites the golden; with
        ``add_baseline`` (a family name) it adds that family's baseline instead, where none of
        the approved ones matches."""
        renderer = made.renderer if made else self.renderer
        if made is not None and made.kind == "timeout":
            outcome = Outcome(
                preset.name,
                "slow",
                f"too slow for this renderer: {made.message}",
                made.seconds,
                golden_renderer=self.renderers.get(preset.name),
            )
        else:
            outcome = self._check(preset, render, update, renderer, add_baseline)
        if made is not None:
            outcome.node, outcome.renderer, outcome.seconds = made.node, made.renderer, made.seconds
        else:
            outcome.renderer = self.renderer
        return outcome

    def _approve(self, key: str, path: Path, png: bytes, renderer: str) -> None:
        """Write a baseline and record its renderer: only ``regress --update`` comes here.
        Both files appear together or neither does (a full disk leaves the approved ones as
        they were, none torn); the OSError is raised."""
        renderers = {**self.renderers, key: renderer}
        staged = StagedFiles()
        try:
            staged.add(path, png)
            staged.add(
                self.renderers_path,
                json.dumps(renderers, indent=2, sort_keys=True).encode("utf-8"),
            )
            staged.commit()
        except BaseException:
            staged.discard()
            raise
        self.renderers = renderers

    def _check(
        self, preset: Preset, render: RenderFn, update: bool, renderer: str, family: str | None
    ) -> Outcome:
        start = time.perf_counter()
        name = preset.name
        try:
            png = render(preset)
        except Exception as exc:  # a render failure is a failed case, not a crash
            return Outcome(name, "error", str(exc), time.perf_counter() - start)
        elapsed = time.perf_counter() - start
        if update and family is None:
            self._approve(name, self.golden_path(name), png, renderer)
            return Outcome(name, "updated", "golden written", elapsed, 0.0, renderer)
        try:
            tolerance, reason = self.preset_tolerance(name)
        except ValueError as exc:
            return Outcome(name, "error", f"tolerance: {exc}", elapsed)
        baselines = self.baselines(name)
        keys = [b.key for b in baselines]
        if not baselines:
            self._write_report(name, png, None, None)
            return Outcome(
                name,
                "missing",
                f"no golden {self.golden_path(name).name}; run `toonlab regress --update` on "
                "purpose",
                elapsed,
            )
        try:
            read = [_read_baseline(b.path) for b in baselines]
        except GoldenFolderError as exc:  # every baseline is read: a broken one is never skipped
            self._write_report(name, png, None, None)
            return Outcome(name, "error", f"cannot read {exc}", elapsed, baselines=keys)
        actual = decode_png(png)
        results = [
            (b, data, compare_images(actual, pixels, tolerance))
            for b, (data, pixels) in zip(baselines, read, strict=True)
        ]
        matched = next(((b, d, r) for b, d, r in results if r.passed), None)
        base, base_png, result = matched or results[0]
        outcome = Outcome(
            name,
            "passed" if matched else "failed",
            "",
            elapsed,
            result.fraction,
            base.renderer,
            result.max_channel_diff,
            baseline=base.key,
            figures=result.figures(),
            tolerance_reason=reason,
            reasons=list(result.reasons),
            baselines=keys,
        )
        if matched is None and family is not None:
            key = f"{name}@{family}"
            self._approve(key, self.golden_dir / f"{key}.png", png, renderer)
            outcome.status, outcome.baseline, outcome.golden_renderer = "added", key, renderer
            outcome.message = f"baseline {key} added (none of {', '.join(keys)} matched)"
            outcome.baselines = [*keys, key] if key not in keys else keys
            return outcome
        outcome.images = self._write_report(name, png, base_png, result.diff_image)
        if matched:
            outcome.message = f"matches {base.key}" + (
                f" (one of {len(keys)} baselines)" if len(keys) > 1 else ""
            )
            if family is not None:
                outcome.message += "; no baseline added"
            return outcome
        outcome.message = (
            "; ".join(result.reasons)
            + f" (against {base.key}"
            + (f", and {len(keys) - 1} other baselines" if len(keys) > 1 else "")
            + f"); see {self.report_dir}/{name}.*.png"
        )
        return outcome

    def _write_report(
        self, name: str, png: bytes, golden: bytes | None, diff: np.ndarray | None
    ) -> dict[str, str]:
        """The actual image (and its baseline and the metric's map) in the report folder."""
        self.report_dir.mkdir(parents=True, exist_ok=True)
        files = {"actual": f"{name}.actual.png"}
        (self.report_dir / files["actual"]).write_bytes(png)
        if golden is not None:
            files["golden"] = f"{name}.golden.png"
            (self.report_dir / files["golden"]).write_bytes(golden)
        if diff is not None:
            files["diff"] = f"{name}.diff.png"
            (self.report_dir / files["diff"]).write_bytes(encode_png(diff))
        return files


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
        elif o.status == "slow":  # past the batch deadline: not a wrong image
            ET.SubElement(case, "skipped", message=o.message)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def write_json(outcomes: list[Outcome], renderer: str, path: Path) -> None:
    """Every preset's outcome, for the record (e.g. the GPU check: how far goldens carry)."""
    record = {
        "renderer": renderer,
        "tolerance": DEFAULT_TOLERANCE.as_dict(),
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
                "baseline": o.baseline,
                "baselines": o.baselines,
                "figures": o.figures,
                "reasons": o.reasons,
                "tolerance_reason": o.tolerance_reason,
            }
            for o in outcomes
        ],
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=2))
