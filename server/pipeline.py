"""A preset as a frame graph: the material's scene pass, each ``edges`` entry, each ``post``
entry, in order (plain data, no GL).

This is the one place that joins the technique registry to the render core, and the one place
that names targets: ``entries`` gives each edge and post entry its suffix (a repeated
technique's targets get ``-2``, ``-3``, …) and its declared targets; ``frame_targets`` (the
API's ``?target=`` check and the page's inspector, through ``POST /api/targets``) and
``build_graph`` (the worker) both read it, and the graph refuses a technique whose passes do
not make exactly what it declared.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Literal

from . import techniques
from .preset import Preset
from .render.camera import camera_matrices
from .render.graph import FrameGraph, TargetInfo
from .render.lowering import GraphBuilder
from .render.plan import BASE_TARGETS, Pass, SceneInfo, ScreenPass
from .schema_types import rgb
from .techniques.base import Technique

TARGET_DESCRIPTIONS = {
    "final": "the finished image, after edge and post passes",
    "color": "the scene pass alone (the material technique)",
    "normal": "view-space normals as n * 0.5 + 0.5",
    "depth": "linear depth between the camera's near and far planes, near is black",
}
assert tuple(TARGET_DESCRIPTIONS) == BASE_TARGETS

# The scene target's format per the preset's ``hdr`` (moderngl dtypes: f2 RGBA16F, f4 RGBA32F).
SCENE_DTYPES: dict[str, Literal["f1", "f2", "f4"]] = {"off": "f1", "rgba16f": "f2", "rgba32f": "f4"}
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
    for entry in entries(preset):
        for name in entry.targets():
            if all(t.name != name for t in out):
                out.append(TargetInfo(name, entry.title))
    return out


def available_targets(preset: Preset) -> list[str]:
    return [t.name for t in frame_targets(preset)]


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


def build_graph(preset: Preset, info: SceneInfo) -> FrameGraph:
    info = replace(info, hdr=preset.hdr != "off")
    material = techniques.get(preset.material.technique).build(preset.material.params, info)
    builder = GraphBuilder(preset.width, preset.height, info.samples, SCENE_DTYPES[preset.hdr])
    builder.scene(material, rgb(preset.scene.background))
    builder.gbuffer()
    builder.show_depth(camera_matrices(preset.scene.camera, preset.width, preset.height))
    for entry in entries(preset):
        built: list[Pass] = list(entry.technique.build(entry.params, info))
        names = {p.name for p in built}
        declared = set(entry.technique.target_names(entry.params))
        if names != declared:  # a technique bug (tested over every technique's switches)
            raise RuntimeError(
                f"{entry.technique.name} built passes {sorted(names)}, not its declared "
                f"targets {sorted(declared)}"
            )
        builder.add(_renamed(built, entry.suffix, names))
    return builder.finish(frame_targets(preset))


__all__ = [
    "TARGET_DESCRIPTIONS",
    "available_targets",
    "build_graph",
    "entries",
    "frame_targets",
]
