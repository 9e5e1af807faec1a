"""What crosses the pipe between the web process and a render worker."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..config import DEFAULT_MAX_VECTOR_EDGES, Settings


@dataclass(frozen=True)
class WorkerConfig:
    """Plain, picklable settings a spawned worker needs (it does not re-read the environment)."""

    shaders_dir: str
    meshes_dir: str
    uploads_dir: str
    textures_dir: str
    egl_device: int | None
    llvmpipe_threads: int | None
    max_triangles: int
    png_compress_level: int
    cache_dir: str | None = None  # prepared meshes on disk (server/render/meshes/disk_cache.py)
    target_cache_bytes: int = 512 * 1024 * 1024  # render targets kept between frames
    max_vector_edges: int = DEFAULT_MAX_VECTOR_EDGES  # the vector export's mesh limit

    @classmethod
    def from_settings(cls, s: Settings) -> WorkerConfig:
        return cls(
            str(s.shaders_dir),
            str(s.meshes_dir),
            str(s.uploads_dir),
            str(s.textures_dir),
            s.egl_device,
            s.llvmpipe_threads,
            s.max_triangles,
            s.png_compress_level,
            str(s.cache_dir),
            s.target_cache_mb * 1024 * 1024,
            s.max_vector_edges,
        )


class WorkerError(Exception):
    """A job failed; ``kind`` says how (shader, preset, mesh, target, internal, ...)."""

    def __init__(self, kind: str, detail: Any) -> None:
        super().__init__(f"{kind}: {detail}")
        self.kind = kind
        self.detail = detail


class WorkerTimeout(WorkerError):
    """The job ran past its deadline; the worker was killed and replaced."""


class WorkerCrashed(WorkerError):
    """The worker died during the job (killed from outside, or the driver crashed)."""
