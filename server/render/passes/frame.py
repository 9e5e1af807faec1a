"""What every pass of one frame shares: the GL context, caches, mesh, uniforms and targets."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import moderngl

from ..gpu_cache import GpuCache, Target
from ..meshes.mesh import MeshData
from ..shader_source import ShaderFiles


@dataclass
class FrameState:
    ctx: moderngl.Context
    cache: GpuCache
    files: ShaderFiles
    mesh: MeshData
    normals: str  # the preset's normal mode for the shaded mesh
    crease_split: float  # its crease angle (auto normals)
    common: dict[str, Any]  # the scene uniforms (shaders/README.md's table)
    width: int
    height: int
    samples: int
    targets: dict[str, Target] = field(default_factory=dict)
    layers: set[str] = field(default_factory=set)  # targets shown over white in the inspector

    def color_target(
        self,
        key: str,
        samples: int | None = None,
        dtype: str = "f1",
        outputs: int = 1,
        depth: bool = True,
    ) -> Target:
        """A sampled colour target (``outputs`` textures) with depth; with MSAA, a multisampled
        twin to draw into and resolve from. Cached per ``key``: each pass keeps its own."""
        ctx, w, h = self.ctx, self.width, self.height
        samples = self.samples if samples is None else samples

        def make() -> Target:
            texs = []
            for _ in range(outputs):
                tex = ctx.texture((w, h), 4, dtype=dtype)
                tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
                tex.repeat_x = tex.repeat_y = False
                texs.append(tex)
            rb_depth = ctx.depth_renderbuffer((w, h)) if depth else None
            fbo = ctx.framebuffer(texs, rb_depth)
            extra: list[object] = []
            if samples > 1:
                rb = ctx.renderbuffer((w, h), 4, samples=samples, dtype=dtype)
                mdepth = ctx.depth_renderbuffer((w, h), samples=samples)
                extra = [ctx.framebuffer([rb], mdepth), rb, mdepth]
            return Target(fbo, texs, rb_depth, extra)

        return self.cache.target((key, w, h, samples, dtype, outputs, depth), make)

    def image_dtype(self, wanted: str) -> str:
        """The format of a pass that writes the image: what the pass asks for, but never less
        than the scene's own (an HDR frame keeps values over 1 until a tone mapper maps them)."""
        scene = self.targets["color"].textures[0].dtype
        return scene if wanted == "f1" and scene != "f1" else wanted

    def scene_depth(self) -> object:
        """The depth buffer the scene pass drew into (the multisampled one under MSAA)."""
        scene = self.targets["color"]
        return scene.extra[2] if scene.extra else scene.depth

    def layer_target(self, key: str) -> Target:
        """A transparent RGBA layer that shares the scene pass's depth buffer, so ink is tested
        against the surface without drawing the mesh again; with MSAA a multisampled twin (the
        scene's sample count) to draw into and resolve from. The shared buffer belongs to the
        scene target: the layer never releases it."""
        ctx, w, h, samples = self.ctx, self.width, self.height, self.samples
        depth = self.scene_depth()

        def make() -> Target:
            tex = ctx.texture((w, h), 4)
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.repeat_x = tex.repeat_y = False
            if samples > 1:
                rb = ctx.renderbuffer((w, h), 4, samples=samples)
                return Target(
                    ctx.framebuffer([tex]), [tex], None, [ctx.framebuffer([rb], depth), rb]
                )
            return Target(ctx.framebuffer([tex], depth), [tex])

        return self.cache.target((key, w, h, samples, "shared", self.cache.serial(depth)), make)
