"""Render a preset: the scene pass, then each edge and post pass of its plan, in order.

The renderer is the composer: it is handed a planner (``server.pipeline.plan_frame``) that
turns a preset into a ``FramePlan``, runs the scene pass, the G-buffer when a pass or the
caller needs it, then every pass through the runners in ``passes/``, and reads back the one
target the caller asked for ('final' by default, or any intermediate for the pass inspector).
It never imports the techniques.
"""

from __future__ import annotations

import struct
import time as clock
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from ..schema_types import rgb
from .camera import CameraMatrices, camera_matrices
from .gpu_cache import GpuCache, Target
from .meshes.loader import resolve_mesh
from .meshes.mesh import MeshData
from .passes import FrameState, composite, fullscreen, run_layer, run_screen
from .plan import GBUFFER, FramePlan, LayerPass, MaterialPlan, ProgramSpec, SceneInfo
from .shader_source import ShaderFiles
from .timing import PassTimer
from .uniforms import scene_uniforms, set_uniforms

if TYPE_CHECKING:  # the preset model imports the technique registry; only its type is used
    from ..preset import Preset

Planner = Callable[["Preset", SceneInfo], FramePlan]

GBUFFER_PROGRAM = ProgramSpec("scene/mesh.vert", "gbuffer/normal_depth.frag")
SHOW_DEPTH_PROGRAM = ProgramSpec("post/fullscreen.vert", "post/show_depth.frag")
GL_BOOL_TYPES = (0x8B56, 0x8B57, 0x8B58, 0x8B59)  # a uniform's gl_type: bool, bvec2..4


class TargetError(ValueError):
    """The caller asked for a render target this preset does not produce."""


class UniformError(ValueError):
    """A preset's custom uniform value does not fit the uniform's type in the shader."""


@dataclass
class Frame:
    pixels: np.ndarray  # (H, W, 3) uint8, top row first
    render_ms: float
    built: dict[str, int] = field(default_factory=dict)  # what this render had to create
    passes: list[dict[str, float | str | None]] = field(default_factory=list)  # GPU ms each


class Renderer:
    def __init__(
        self,
        ctx: moderngl.Context,
        shaders_dir: Path,
        meshes_dir: Path,
        uploads_dir: Path,
        max_triangles: int = 2_000_000,
        textures_dir: Path | None = None,
        *,
        planner: Planner,
    ) -> None:
        self.ctx = ctx
        self.cache = GpuCache(ctx)
        self.shaders_dir = shaders_dir
        self.meshes_dir = meshes_dir
        self.uploads_dir = uploads_dir
        self.textures_dir = textures_dir
        self.max_triangles = max_triangles
        self.planner = planner
        self.max_samples = int(ctx.info.get("GL_MAX_SAMPLES", 1) or 1)
        self._meshes: dict[tuple[object, ...], MeshData] = {}
        self.last_targets: dict[str, Target] = {}
        self.timer = PassTimer(ctx)
        self.last_output: Target | None = None

    # -- public ---------------------------------------------------------------------------

    def render(
        self,
        preset: Preset,
        target: str = "final",
        time: float = 0.0,
        mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        frame_index: int = 0,
    ) -> Frame:
        before = self.cache.stats.snapshot()
        start = clock.perf_counter()
        samples = min(preset.samples, self.max_samples)
        info = SceneInfo(
            len(preset.scene.lights),
            preset.width,
            preset.height,
            time,
            self.textures_dir,
            self.uploads_dir,
            samples,
        )
        plan = self.planner(preset, info)
        known = plan.target_names()
        if target not in known:
            raise TargetError(f"unknown target {target!r}; this preset has: {', '.join(known)}")
        spec = preset.scene.mesh
        mesh = self.mesh(spec.source, spec.detail)
        cam = camera_matrices(preset.scene.camera, preset.width, preset.height)
        frame = FrameState(
            self.ctx,
            self.cache,
            ShaderFiles(self.shaders_dir, preset.shaders, preset.stages),
            mesh,
            spec.normals,
            spec.crease_angle,
            scene_uniforms(preset, cam, time, mouse, frame_index),
            preset.width,
            preset.height,
            samples,
        )
        self.timer.start_frame()
        self.cache.targets.pin()  # a long chain must not evict its own earlier targets
        try:
            out = self._run(preset, plan, frame, cam, target)
            self.last_targets = frame.targets  # what this frame made, for tests and probes
            self.last_output = out  # the target asked for
            pixels = self._read(out, over_white=target in frame.layers)
        finally:
            self.cache.targets.unpin()
        elapsed = (clock.perf_counter() - start) * 1000.0
        after = self.cache.stats.snapshot()
        built = {k: after[k] - before[k] for k in after}
        return Frame(pixels, elapsed, built, self.timer.results())

    def _run(
        self, preset: Preset, plan: FramePlan, frame: FrameState, cam: CameraMatrices, target: str
    ) -> Target:
        measure = self.timer.measure  # each pass's GPU time, by the target it makes
        with measure("color"):
            image = frame.targets["color"] = self._scene_pass(preset, plan.material, frame)
        if target == "color":
            return image
        if plan.needs_gbuffer() or target in ("normal", "depth"):
            with measure(GBUFFER):
                frame.targets[GBUFFER] = self._gbuffer_pass(frame)
            if target == "normal":
                return frame.targets[GBUFFER]
            if target == "depth":
                with measure("depth"):
                    return self._show_depth(frame, cam)
        # A stencil group's passes share a name (one target built by several draws): the
        # target is done after the last pass of that name.
        last = {step.name: i for i, step in enumerate(plan.passes)}
        for i, step in enumerate(plan.passes):
            with measure(step.name):
                if isinstance(step, LayerPass):
                    layer = frame.targets[step.name] = run_layer(frame, step)
                    if step.composite:
                        image = composite(frame, image, layer, step.name)
                else:
                    out = frame.targets[step.name] = run_screen(frame, step, image)
                    if step.advances:
                        image = out
            if target == step.name and last[step.name] == i:  # nothing later changes it
                return frame.targets[step.name]
        return image

    def mesh(self, source: str, detail: int | None) -> MeshData:
        """CPU-side mesh, cached by source (and the file's size and mtime for user files)."""
        key: tuple[object, ...] = (source, detail)
        kind, _, name = source.partition(":")
        if kind in ("file", "upload"):
            folder = self.meshes_dir if kind == "file" else self.uploads_dir
            try:
                st = (folder / name).stat()
                key += (st.st_size, st.st_mtime_ns)
            except OSError:
                pass
        cached = self._meshes.get(key)
        if cached is None:
            cached = resolve_mesh(
                source, detail, self.meshes_dir, self.uploads_dir, self.max_triangles
            )
            if len(self._meshes) >= 8:
                self._meshes.pop(next(iter(self._meshes)))
            self._meshes[key] = cached
        return cached

    # -- the scene pass and the G-buffer --------------------------------------------------

    def _draw_mesh(
        self, frame: FrameState, target: Target, program: moderngl.Program, clear: tuple
    ) -> None:
        draw_fbo = target.extra[0] if target.extra else target.fbo
        draw_fbo.use()
        draw_fbo.clear(*clear, depth=1.0)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE)
        buffer = self.cache.mesh_buffer(frame.mesh, frame.normals, frame.crease_split)
        self.cache.vao(program, buffer).render(moderngl.TRIANGLES)
        if target.extra:
            self.ctx.copy_framebuffer(target.fbo, draw_fbo)

    def _scene_pass(self, preset: Preset, plan: MaterialPlan, frame: FrameState) -> Target:
        program = self.cache.program(plan.program, frame.files)
        set_uniforms(program, frame.common)
        set_uniforms(program, plan.uniforms)
        self._custom_uniforms(program, preset)
        for unit, (name, spec) in enumerate(plan.textures.items()):
            self.cache.texture(spec).use(location=unit)
            set_uniforms(program, {name: unit})
        target = frame.color_target("color", dtype=plan.dtype)  # f2/f4: the preset's hdr
        self._draw_mesh(frame, target, program, (*rgb(preset.scene.background), 1.0))
        return target

    def _custom_uniforms(self, program: moderngl.Program, preset: Preset) -> None:
        """The preset's ``uniforms`` (user-declared in edited GLSL); a list is one vecN."""
        for name, value in preset.uniforms.items():
            member = program.get(name, None)
            if not isinstance(member, moderngl.Uniform):
                continue  # not declared, or optimised away: nothing to set
            if isinstance(value, bool) and member.gl_type not in GL_BOOL_TYPES:
                # Booleans are not numbers: true/false only for a uniform declared bool.
                raise UniformError(
                    f"uniforms.{name}: true/false is only for a 'uniform bool'; the shader "
                    "declares it with another type, so give a number"
                )
            try:
                set_uniforms(program, {name: tuple(value) if isinstance(value, list) else value})
            except (struct.error, TypeError, ValueError):
                raise UniformError(
                    f"uniforms.{name}: the shader declares it with {member.dimension} "
                    f"component(s); got {value!r}"
                ) from None

    def _gbuffer_pass(self, frame: FrameState) -> Target:
        """Normal (RGB) and linear depth (A) in one float target, the seed's layout."""
        program = self.cache.program(GBUFFER_PROGRAM, frame.files)
        set_uniforms(program, frame.common)
        target = frame.color_target(GBUFFER, samples=1, dtype="f4")
        self._draw_mesh(frame, target, program, (0.5, 0.5, 1.0, 1.0))
        return target

    def _show_depth(self, frame: FrameState, cam: CameraMatrices) -> Target:
        program = self.cache.program(SHOW_DEPTH_PROGRAM, frame.files)
        frame.targets[GBUFFER].textures[0].use(location=0)
        # Meshes are normalised to the unit sphere at the origin: stretch grey over its depths.
        centre = float(np.dot(-cam.eye, cam.forward))
        span = cam.far - cam.near
        lo, hi = ((centre - 1.05 - cam.near) / span, (centre + 1.05 - cam.near) / span)
        set_uniforms(program, {"u_gbuffer": 0, "u_depth_range": (max(lo, 0.0), hi)})
        target = frame.color_target("show_depth", samples=1, depth=False)
        fullscreen(frame, target, program)
        return target

    def read_float(self, target: Target) -> np.ndarray:
        """(H, W, 4) float32 of a target's first texture, top row first (tests, probes)."""
        tex = target.textures[0]
        w, h = tex.size
        raw = tex.read(alignment=1)
        dtype = {"f1": np.uint8, "f2": np.float16}.get(tex.dtype, np.float32)
        values = np.frombuffer(raw, dtype=dtype).reshape(h, w, tex.components)
        if dtype == np.uint8:
            values = values.astype(np.float32) / 255.0
        values = values.astype(np.float32, copy=False)
        return np.ascontiguousarray(values[::-1])

    def _read(self, target: Target, over_white: bool = False) -> np.ndarray:
        """RGB bytes of a target; an ink layer (transparent where no ink) is shown over white."""
        if over_white:
            rgba = self.read_float(target)
            rgb_ = rgba[..., :3] + (1.0 - rgba[..., 3:4])
            return np.clip(np.round(rgb_ * 255.0), 0, 255).astype(np.uint8)
        tex = target.textures[0]
        w, h = tex.size
        if tex.dtype == "f1":
            raw = target.fbo.read(components=3, alignment=1)
            pixels = np.frombuffer(raw, dtype=np.uint8).reshape(h, w, 3)
        else:
            raw = target.fbo.read(components=3, alignment=1, dtype="f4")
            values = np.frombuffer(raw, dtype=np.float32).reshape(h, w, 3)
            pixels = np.clip(np.round(values * 255.0), 0, 255).astype(np.uint8)
        # GL's first row is the bottom one; images are top-down.
        return np.ascontiguousarray(pixels[::-1])
