"""Prepared meshes on disk, so that a restarted render worker does not prepare them again.

A worker killed at its deadline loses its in-memory caches; the mesh that made it slow would
be prepared again by the next attempt. Here each prepared mesh (the distinct vertex rows and
the triangle indices the GPU buffers are made from) is one ``.npz`` of two ``.npy`` arrays,
named by a hash of everything it is derived from: the mesh's content digest, the normals mode
and (for 'auto') the crease angle, plus a format version. Files are written atomically; one
that cannot be read or does not hold what a prepared mesh holds is deleted and recomputed.
The folder is kept under a size bound by deleting the least recently used files.

The worker configures the process-wide cache at start (``configure``); without that nothing is
kept on disk (tests, the CLI without a worker).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import zipfile
from pathlib import Path

import numpy as np

from ...atomic import write_atomic
from .mesh import MeshData

FORMAT = 1  # bump when the layout of the prepared arrays changes
SUFFIX = ".npz"
DEFAULT_MAX_BYTES = 512 * 1024 * 1024


class PreparedMeshCache:
    def __init__(self, folder: Path, max_bytes: int = DEFAULT_MAX_BYTES) -> None:
        self.folder = folder
        self.max_bytes = max_bytes

    @staticmethod
    def key(mesh: MeshData, normals: str, crease_angle: float) -> str:
        angle = repr(float(crease_angle)) if normals == "auto" else ""
        text = f"v{FORMAT}:{mesh.digest()}:{normals}:{angle}"
        return hashlib.sha256(text.encode()).hexdigest()[:40]

    def path(self, key: str) -> Path:
        return self.folder / f"{key}{SUFFIX}"

    def get(self, key: str) -> tuple[np.ndarray, np.ndarray] | None:
        path = self.path(key)
        try:
            with np.load(path, allow_pickle=False) as archive:
                vertices, indices = archive["vertices"], archive["indices"]
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            path.unlink(missing_ok=True)  # corrupt or truncated: recompute and rewrite
            return None
        if not _valid(vertices, indices):
            path.unlink(missing_ok=True)
            return None
        with contextlib.suppress(OSError):
            os.utime(path)  # recently used: evicted last
        return vertices, indices

    def put(self, key: str, vertices: np.ndarray, indices: np.ndarray) -> None:
        buf = io.BytesIO()
        np.savez(buf, vertices=vertices, indices=indices)
        try:
            write_atomic(self.path(key), buf.getvalue())
            self.evict()
        except OSError:
            pass  # a full or read-only disk only costs the next worker the preparation

    def evict(self) -> None:
        """Delete the least recently used files until the folder is within its bound."""
        entries = []
        for path in self.folder.glob(f"*{SUFFIX}"):
            try:
                st = path.stat()
            except OSError:
                continue
            entries.append((st.st_mtime_ns, st.st_size, path))
        total = sum(size for _, size, _ in entries)
        for _, size, path in sorted(entries):
            if total <= self.max_bytes:
                break
            path.unlink(missing_ok=True)
            total -= size


def _valid(vertices: np.ndarray, indices: np.ndarray) -> bool:
    return (
        vertices.dtype == np.float32
        and vertices.ndim == 2
        and vertices.shape[1] == 7
        and indices.dtype == np.uint32
        and indices.ndim == 1
        and len(indices) % 3 == 0
        and (not len(indices) or int(indices.max()) < len(vertices))
    )


_active: list[PreparedMeshCache] = []


def configure(folder: Path | None, max_bytes: int = DEFAULT_MAX_BYTES) -> None:
    """Use ``folder`` for this process's prepared meshes (None: keep nothing on disk)."""
    _active.clear()
    if folder is not None:
        _active.append(PreparedMeshCache(folder, max_bytes))


def active() -> PreparedMeshCache | None:
    return _active[0] if _active else None
