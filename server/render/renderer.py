"""Render a preset: its frame graph, run by the executor, and the asked target read back.

The renderer is handed a graph builder (``server.pipeline.build_graph``) that turns a preset
into a ``FrameGraph``; it loads the mesh, runs the nodes the asked target needs (executor.py:
each draw with its whole state, targets pooled by description and bounded in bytes) and reads
back the one target the caller asked for ('final' by default, or any intermediate for the pass
inspector). It never imports the techniques.
"""

from __future__ import annotations

import time as clock
from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from .binding import UniformError, UnsetUniformError
from .camera import camera_matrices
from .executor import Executor
from .gpu_cache import GpuCache
from .graph import FrameGraph
from .meshes.loader import resolve_mesh
from .meshes.mesh import MeshData
from .passes import FrameState
from .plan import SceneInfo
from .shader_source import ShaderFiles
from .store_rounding import half_float_rounding
from .target_pool import DEFAULT_BUDGET, Target, TargetPool
from .timing import PassTimer
from .uniforms import scene_uniforms

if TYPE_CHECKING:  # the preset model imports the technique registry; only its type is used
    from ..preset import Preset

# (preset, scene, the targets asked for) -> the frame's graph
FramePlanner = Callable[["Preset", SceneInfo, Collection[str]], FrameGraph]

__all__ = [
    "DrawRefusedError",
    "Frame",
    "Renderer",
    "TargetError",
    "UniformError",
    "UnsetUniformError",
]


class TargetError(ValueError):
    """The caller asked for a render target this preset does not produce."""


class DrawRefusedError(ValueError):
    """OpenGL refused a draw of the preset's edited GLSL (e.g. two sampler types on one unit):
    the frame would be wrong, so it is an error naming the GL error, not an image."""


@dataclass
class Frame:
    pixels: np.ndarray  # (H, W, 3) uint8, top row first
    render_ms: float
    built: dict[str, int] = field(default_factory=dict)  # what this render had to create
    passes: list[dict[str, float | str | None]] = field(default_factory=list)  # GPU ms each
    target_bytes: int = 0  # the most render-target memory in use at once during the frame
    readback_ms: float = 0.0  # of render_ms: glReadPixels (it waits for the draws) and the copy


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
        planner: FramePlanner,
        target_cache_bytes: int = DEFAULT_BUDGET,
    ) -> None:
        self.ctx = ctx
        self.cache = GpuCache(ctx)
        # moderngl re-binds the framebuffer it last saw bound after creating a new one; if that
        # one was released, the re-bind of a deleted name is GL_INVALID_OPERATION. So bind a
        # 1x1 framebuffer that is never released before releasing any target.
        self._idle = ctx.simple_framebuffer((1, 1))
        self.pool = TargetPool(ctx, target_cache_bytes, before_release=self._idle.use)
        self.shaders_dir = shaders_dir
        self.meshes_dir = meshes_dir
        self.uploads_dir = uploads_dir
        self.textures_dir = textures_dir
        self.max_triangles = max_triangles
        self.planner = planner
        self.max_samples = int(ctx.info.get("GL_MAX_SAMPLES", 1) or 1)
        self.half_rounding = half_float_rounding(ctx, self._idle)
        self.texture_barrier = ctx.version_code >= 450  # glTextureBarrier is core in 4.5
        self._meshes: dict[tuple[object, ...], MeshData] = {}
        self.timer = PassTimer(ctx)
        self.executor = Executor(self.pool, self.timer)
        self.last_targets: dict[str, Target] = {}
        self.last_output: Target | None = None

    # -- public ---------------------------------------------------------------------------

    def render(
        self,
        preset: Preset,
        target: str = "final",
        time: float = 0.0,
        mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        frame_index: int = 0,
        keep: Collection[str] = (),
    ) -> Frame:
        """Render ``target``; the targets named in ``keep`` stay readable in ``last_targets``
        (by node name) until the next render, as the asked one does in ``last_output``."""
        before = self.cache.stats.snapshot()
        created = self.pool.created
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
            half_rounding=self.half_rounding,
            texture_barrier=self.texture_barrier,
        )
        graph = self.planner(preset, info, (target, *keep))
        known = graph.names()
        for name in (target, *keep):
            if name not in known:
                raise TargetError(f"unknown target {name!r}; this preset has: {', '.join(known)}")
        spec = preset.scene.mesh
        mesh = self.mesh(spec.source, spec.detail, spec.up)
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
            dict(preset.uniforms),
        )
        self.timer.start_frame()
        _ = self.ctx.error  # glGetError clears: what follows is this frame's own
        try:
            live = self.executor.run(graph, frame, target, keep)
            self.last_targets = {graph.node_of(k): live[graph.node_of(k)] for k in (target, *keep)}
            node = graph.node_of(target)
            self.last_output = out = live[node]
            read_start = clock.perf_counter()
            pixels = self._read(out, over_white=graph.node(node).over_white)
            readback_ms = (clock.perf_counter() - read_start) * 1000.0
            peak = self.pool.peak_bytes
            self._check_gl(preset)
        finally:
            self.executor.end_frame()
        elapsed = (clock.perf_counter() - start) * 1000.0
        after = self.cache.stats.snapshot()
        built = {k: after[k] - before[k] for k in after}
        built["framebuffers_created"] = self.pool.created - created
        return Frame(pixels, elapsed, built, self.timer.results(), peak, readback_ms)

    def _check_gl(self, preset: Preset) -> None:
        """A GL error during the frame: the edited GLSL's doing (a 422 naming it) or a bug."""
        error = self.ctx.error
        if error == "GL_NO_ERROR":
            return
        if preset.shaders or preset.stages:
            raise DrawRefusedError(
                f"OpenGL refused a draw of this frame ({error}) with the edited shaders: check "
                "them (samplers of two types on one unit, a sampler type that does not match "
                "its texture)"
            )
        raise RuntimeError(f"OpenGL error {error} during a frame of the project's own shaders")

    def mesh(self, source: str, detail: int | None, up: str = "y") -> MeshData:
        """CPU-side mesh, cached by source and up axis (and the file's size and mtime for user
        files)."""
        key: tuple[object, ...] = (source, detail, up)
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
                source, detail, self.meshes_dir, self.uploads_dir, self.max_triangles, up
            )
            if len(self._meshes) >= 8:
                self._meshes.pop(next(iter(self._meshes)))
            self._meshes[key] = cached
        return cached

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
