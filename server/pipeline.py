"""A preset as a frame graph: the material's scene pass, each ``edges`` entry, each ``post``
entry, in order (plain data, no GL). The one place that joins the technique registry to the
render core; the names of the targets come from ``server/targets.py`` (which the web process
reads without importing the render core), and the graph refuses a technique whose passes do
not make exactly what it declared.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import replace
from typing import Literal

from . import techniques
from .preset import Preset
from .render.camera import camera_matrices
from .render.fusion import FUSED_FRAGMENT, fuse
from .render.graph import FrameGraph
from .render.lowering import GraphBuilder
from .render.plan import IMAGE, Pass, SceneInfo, ScreenPass
from .schema_types import rgb
from .targets import Entry, entries, frame_targets

# The scene target's format per the preset's ``hdr`` (moderngl dtypes: f2 RGBA16F, f4 RGBA32F).
SCENE_DTYPES: dict[str, Literal["f1", "f2", "f4"]] = {"off": "f1", "rgba16f": "f2", "rgba32f": "f4"}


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


def build_graph(preset: Preset, info: SceneInfo, asked: Collection[str] = ()) -> FrameGraph:
    """The preset's frame graph. Consecutive per-pixel post effects are fused into one pass
    unless a target between them is ``asked`` for (then the run is split there, so the asked
    target is made as it is unfused)."""
    info = replace(info, hdr=preset.hdr != "off")
    material = techniques.get(preset.material.technique).build(preset.material.params, info)
    # The files the preset edits or redirects: what runs as written (the scene's G-buffer
    # output, fusion: lowering.py, _fusable).
    edited = frozenset(preset.shaders) | frozenset(preset.stages)
    builder = GraphBuilder(
        preset.width,
        preset.height,
        info.samples,
        SCENE_DTYPES[preset.hdr],
        asked=frozenset(asked),
        texture_barrier=info.texture_barrier,
        edited=edited,
    )
    builder.scene(material, rgb(preset.scene.background))
    builder.gbuffer()
    builder.show_depth(camera_matrices(preset.scene.camera, preset.width, preset.height))
    if material.passes:  # the material's own views (its declared targets, server/targets.py)
        builder.add(material.passes)
    run: list[tuple[Entry, ScreenPass]] = []

    def flush() -> None:
        if len(run) > 1:
            effects = [(e.technique.pixel_effect, p) for e, p in run]
            dtype = SCENE_DTYPES[preset.hdr]
            builder.add([fuse(effects, dtype, info.half_rounding)])  # type: ignore[arg-type]
            builder.folded.update(p.name for _, p in run[:-1])  # made inside the fused pass
        elif run:
            builder.add([run[0][1]])
        run.clear()

    for entry in entries(preset):
        built: list[Pass] = list(entry.technique.build(entry.params, info))
        names = {p.name for p in built}
        declared = set(entry.technique.target_names(entry.params))
        if names != declared:  # a technique bug (tested over every technique's switches)
            raise RuntimeError(
                f"{entry.technique.name} built passes {sorted(names)}, not its declared "
                f"targets {sorted(declared)}"
            )
        passes = _renamed(built, entry.suffix, names)
        if _fusable(entry, passes, edited):
            run.append((entry, passes[0]))  # type: ignore[arg-type]
            if passes[0].name in asked:  # asked for: the run ends with it
                flush()
            continue
        flush()
        builder.add(passes)
    flush()
    return builder.finish(frame_targets(preset))


def _fusable(entry: Entry, passes: list[Pass], edited: frozenset[str]) -> bool:
    """A per-pixel effect in one plain pass of the image, its shaders as the project has them
    (an edited one runs as the user wrote it: ``edited`` the preset's overridden and redirected
    files; the fused pass includes only its run's libraries, each among its technique's files)."""
    tech = entry.technique
    if tech.pixel_effect is None or len(passes) != 1:
        return False
    step = passes[0]
    files = {*tech.shader_files, FUSED_FRAGMENT}
    return (
        isinstance(step, ScreenPass)
        and step.advances
        and step.stencil is None
        and step.inputs == {"u_image": IMAGE}
        and not files & edited
    )


__all__ = ["build_graph"]
