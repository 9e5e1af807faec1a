"""What every draw of one frame shares: the GL context, caches, mesh and uniforms."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import moderngl

from ..gpu_cache import GpuCache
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
    custom: dict[str, Any] = field(default_factory=dict)  # the preset's ``uniforms``
