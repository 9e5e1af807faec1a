"""A preset as a list of passes: the material's scene pass, each ``edges`` entry, each ``post``
entry, in order (plain data, no GL).

This is the one place that joins the technique registry to the render core: the renderer is
handed ``plan_frame`` and runs what it returns, so ``server/render`` never imports techniques.
Target names come from each technique's declared ``targets``; an entry that repeats a technique
gets its names suffixed ``-2``, ``-3``, … so every intermediate stays addressable.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

from . import techniques
from .preset import Preset
from .render.plan import BASE_TARGETS, FramePlan, MaterialPlan, Pass, SceneInfo, ScreenPass

TARGET_DESCRIPTIONS = {
    "final": "the finished image, after edge and post passes",
    "color": "the scene pass alone (the material technique)",
    "normal": "view-space normals as n * 0.5 + 0.5",
    "depth": "linear depth between the camera's near and far planes, near is black",
}


def _entries(preset: Preset) -> list:
    return [*preset.edges, *preset.post]


def _suffixes(preset: Preset) -> list[str]:
    """'' for the first entry of each technique, '-2', '-3', … for later ones."""
    seen: dict[str, int] = {}
    out = []
    for entry in _entries(preset):
        seen[entry.technique] = seen.get(entry.technique, 0) + 1
        out.append("" if seen[entry.technique] == 1 else f"-{seen[entry.technique]}")
    return out


def available_targets(preset: Preset) -> list[str]:
    """Every target the preset's passes produce, known without building them."""
    names = list(BASE_TARGETS)
    for entry, suffix in zip(_entries(preset), _suffixes(preset), strict=True):
        for extra in techniques.get(entry.technique).target_names(entry.params):
            if extra + suffix not in names:
                names.append(extra + suffix)
    return names


def _renamed(passes: list[Pass], suffix: str, own: set[str]) -> list[Pass]:
    if not suffix:
        return passes
    out: list[Pass] = []
    for p in passes:
        if isinstance(p, ScreenPass):
            inputs = {k: v + suffix if v in own else v for k, v in p.inputs.items()}
            out.append(replace(p, name=p.name + suffix, inputs=inputs))
        else:
            out.append(replace(p, name=p.name + suffix))
    return out


# The scene target's format per the preset's ``hdr`` (moderngl dtypes: f2 RGBA16F, f4 RGBA32F).
SCENE_DTYPES: dict[str, Literal["f1", "f2", "f4"]] = {"off": "f1", "rgba16f": "f2", "rgba32f": "f4"}


def plan_frame(preset: Preset, info: SceneInfo) -> FramePlan:
    info = replace(info, hdr=preset.hdr != "off")
    material: MaterialPlan = techniques.get(preset.material.technique).build(
        preset.material.params, info
    )
    material = replace(material, dtype=SCENE_DTYPES[preset.hdr])
    passes: list[Pass] = []
    for entry, suffix in zip(_entries(preset), _suffixes(preset), strict=True):
        tech = techniques.get(entry.technique)
        built: list[Pass] = list(tech.build(entry.params, info))
        names = {p.name for p in built}
        if names != set(tech.target_names(entry.params)):  # a technique bug (tested)
            raise RuntimeError(f"{tech.name} built passes {names}, not its declared targets")
        passes.extend(_renamed(built, suffix, names))
    return FramePlan(material, passes)


__all__ = [
    "BASE_TARGETS",
    "TARGET_DESCRIPTIONS",
    "available_targets",
    "plan_frame",
]
