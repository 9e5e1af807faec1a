"""Render a preset: scene pass, optional G-buffer, then (later) edge and post passes.

The pipeline owns its render targets through the GPU cache and reads back the one the caller
asked for ('final' by default, or any intermediate target for the pass inspector).
"""

from __future__ import annotations

import struct
import time as clock
from dataclasses import dataclass, field
from pathlib import Path

import moderngl
import numpy as np

from .. import techniques
from ..preset import Preset
from ..schema_types import rgb
from ..techniques.base import SceneInfo
from .camera import CameraMatrices, camera_matrices
from .gpu_cache import GpuCache, Target
from .meshes.loader import resolve_mesh
from .meshes.mesh import MeshData
from .plan import MaterialPlan, ProgramSpec
from .shader_source import ShaderFiles
from .targets import available_targets
from .uniforms import scene_uniforms, set_uniforms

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


class Renderer:
    def __init__(
        self,
        ctx: moderngl.Context,
        shaders_dir: Path,
        meshes_dir: Path,
        uploads_dir: Path,
        max_triangles: int = 2_000_000,
        textures_dir: Path | None = None,
    ) -> None:
        self.ctx = ctx
        self.cache = GpuCache(ctx)
        self.shaders_dir = shaders_dir
        self.meshes_dir = meshes_dir
        self.uploads_dir = uploads_dir
        self.textures_dir = textures_dir
        self.max_triangles = max_triangles
        self.max_samples = int(ctx.info.get("GL_MAX_SAMPLES", 1) or 1)
        self._meshes: dict[tuple[object, ...], MeshData] = {}

    # -- public ---------------------------------------------------------------------------

    def render(self, preset: Preset, target: str = "final", time: float = 0.0) -> Frame:
        known = available_targets(preset)
        if target not in known:
            raise TargetError(f"unknown target {target!r}; this preset has: {', '.join(known)}")
        before = self.cache.stats.snapshot()
        start = clock.perf_counter()
        files = ShaderFiles(self.shaders_dir, preset.shaders)
        spec = preset.scene.mesh
        mesh = self.mesh(spec.source, spec.detail)
        buffer = self.cache.mesh_buffer(mesh, spec.normals, spec.crease_angle)
        cam = camera_matrices(preset.scene.camera, preset.width, preset.height)
        common = scene_uniforms(preset, cam, time)
        info = SceneInfo(
            len(preset.scene.lights),
            preset.width,
            preset.height,
            time,
            self.textures_dir,
            self.uploads_dir,
        )
        entry = preset.material
        plan: MaterialPlan = techniques.get(entry.technique).build(entry.params, info)

        color = self._scene_pass(preset, plan, files, buffer, common)
        if target in ("final", "color"):
            out = color
        else:
            gbuffer = self._gbuffer_pass(preset, files, buffer, common)
            out = gbuffer if target == "normal" else self._show_depth(preset, files, gbuffer, cam)
        pixels = self._read(out)
        elapsed = (clock.perf_counter() - start) * 1000.0
        after = self.cache.stats.snapshot()
        return Frame(pixels, elapsed, {k: after[k] - before[k] for k in after})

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

    # -- passes ---------------------------------------------------------------------------

    def _color_target(self, w: int, h: int, samples: int, dtype: str = "f1") -> Target:
        """A sampled colour texture + depth; with MSAA, a multisampled twin to resolve from."""
        ctx = self.ctx

        def make() -> Target:
            tex = ctx.texture((w, h), 4, dtype=dtype)
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.repeat_x = tex.repeat_y = False
            depth = ctx.depth_renderbuffer((w, h))
            fbo = ctx.framebuffer([tex], depth)
            extra: list[object] = []
            if samples > 1:
                rb = ctx.renderbuffer((w, h), 4, samples=samples, dtype=dtype)
                mdepth = ctx.depth_renderbuffer((w, h), samples=samples)
                extra = [ctx.framebuffer([rb], mdepth), rb, mdepth]
            return Target(fbo, [tex], depth, extra)

        return self.cache.target(("color", w, h, samples, dtype), make)

    def _draw_mesh(self, target: Target, program: moderngl.Program, buffer, clear: tuple) -> None:
        draw_fbo = target.extra[0] if target.extra else target.fbo
        draw_fbo.use()
        draw_fbo.clear(*clear, depth=1.0)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE)
        self.cache.vao(program, buffer).render(moderngl.TRIANGLES)
        if target.extra:
            self.ctx.copy_framebuffer(target.fbo, draw_fbo)

    def _scene_pass(
        self, preset: Preset, plan: MaterialPlan, files: ShaderFiles, buffer, common: dict
    ) -> Target:
        program = self.cache.program(plan.program, files)
        set_uniforms(program, common)
        set_uniforms(program, plan.uniforms)
        self._custom_uniforms(program, preset)
        for unit, (name, spec) in enumerate(plan.textures.items()):
            self.cache.texture(spec).use(location=unit)
            set_uniforms(program, {name: unit})
        samples = min(preset.samples, self.max_samples)
        target = self._color_target(preset.width, preset.height, samples)
        self._draw_mesh(target, program, buffer, (*rgb(preset.scene.background), 1.0))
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

    def _gbuffer_pass(self, preset: Preset, files: ShaderFiles, buffer, common: dict) -> Target:
        """Normal (RGB) and linear depth (A) in one float target, the seed's layout."""
        program = self.cache.program(GBUFFER_PROGRAM, files)
        set_uniforms(program, common)
        target = self._color_target(preset.width, preset.height, 1, dtype="f4")
        self._draw_mesh(target, program, buffer, (0.5, 0.5, 1.0, 1.0))
        return target

    def _show_depth(
        self, preset: Preset, files: ShaderFiles, gbuffer: Target, cam: CameraMatrices
    ) -> Target:
        program = self.cache.program(SHOW_DEPTH_PROGRAM, files)
        gbuffer.textures[0].use(location=0)
        # Meshes are normalised to the unit sphere at the origin: stretch grey over its depths.
        centre = float(np.dot(-cam.eye, cam.forward))
        span = cam.far - cam.near
        lo, hi = ((centre - 1.05 - cam.near) / span, (centre + 1.05 - cam.near) / span)
        set_uniforms(program, {"u_gbuffer": 0, "u_depth_range": (max(lo, 0.0), hi)})
        target = self._color_target(preset.width, preset.height, 1)
        self._fullscreen(target, program)
        return target

    def _fullscreen(self, target: Target, program: moderngl.Program) -> None:
        target.fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST)
        vao = self.cache.vaos.get(("fullscreen", program.glo))
        if vao is None:
            vao = self.cache.vaos.put(
                ("fullscreen", program.glo), self.ctx.vertex_array(program, [])
            )
        vao.render(moderngl.TRIANGLES, vertices=3)

    def _read(self, target: Target) -> np.ndarray:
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
