"""Prepared meshes on disk, so that a restarted render worker does not prepare them again.

A worker killed at its deadline loses its in-memory caches; the mesh that made it slow would
be prepared again by the next attempt. Here each prepared mesh (the distinct vertex rows and
the triangle indices the GPU buffers are made from) is one uncompressed ``.npz`` named by a
hash of everything it is derived from: the mesh's content digest, the normals mode and (for
'auto') the crease angle, plus a format version. The folder is kept under a size bound by
deleting the least recently used files.

It is a cache, so it is never trusted and never fatal. An entry is used only if it proves it
belongs to its key: it is read without following a link and only if it is a regular file no
larger than the mesh implies (a FIFO, a folder or a device is not opened for reading), it holds
exactly the three stored arrays (no compression: a small file cannot inflate into a large one),
its stored identity (the text the name hashes) is the key's, and its shapes are the mesh's (one
index per triangle corner, at most one vertex row per corner, indices and material ids in
range, finite values). Anything else is recomputed and replaced. A folder that cannot be used
(a file in its place, no permission) means no disk cache, with one warning in the log, and the
renders go on. (diskcache was considered: it pickles values by default, keeps an SQLite index
that can itself be damaged, and checks no entry against its key, so it would need all of this
on top.)

The worker configures the process-wide cache at start (``configure``); without that nothing is
kept on disk (tests, the CLI without a worker).
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import io
import logging
import os
import stat
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...atomic import write_atomic
from .mesh import MeshData

log = logging.getLogger("toonlab.meshes")

FORMAT = 2  # bump when the layout of the prepared arrays changes
SUFFIX = ".npz"
DEFAULT_MAX_BYTES = 512 * 1024 * 1024
ROW = 7  # float32 per vertex row: position, normal, material id
UV_ROW = 10  # a mesh with UVs: then u, v, 1
MEMBERS = ("identity.npy", "vertices.npy", "indices.npy")
OVERHEAD = 4096  # zip and .npy headers and the identity text, generously


class BadEntry(ValueError):
    """An entry that is not what its key says it is."""


@dataclass(frozen=True)
class CacheKey:
    """What an entry must be: its file name, the identity text stored inside it, and the
    sizes its mesh implies."""

    name: str  # a hash of identity: the file name
    identity: str
    corners: int  # 3 x triangles: exactly this many indices
    materials: int  # material ids are 0..materials-1
    row: int = ROW  # float32 per vertex row (UV_ROW for a mesh with UVs)

    def max_bytes(self) -> int:
        return self.corners * (self.row * 4 + 4) + OVERHEAD


class PreparedMeshCache:
    def __init__(self, folder: Path, max_bytes: int = DEFAULT_MAX_BYTES) -> None:
        self.folder = folder
        self.max_bytes = max_bytes
        self.disabled = ""  # why the folder is not used ("": it is)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            self._disable(exc)

    @staticmethod
    def key(mesh: MeshData, normals: str, crease_angle: float) -> CacheKey:
        angle = repr(float(crease_angle)) if normals == "auto" else ""
        identity = f"v{FORMAT}:{mesh.digest()}:{normals}:{angle}"
        return CacheKey(
            hashlib.sha256(identity.encode()).hexdigest()[:40],
            identity,
            3 * len(mesh.faces),
            max(len(mesh.material_names), 1),
            ROW if mesh.uv is None else UV_ROW,
        )

    def path(self, key: CacheKey) -> Path:
        return self.folder / f"{key.name}{SUFFIX}"

    def get(self, key: CacheKey) -> tuple[np.ndarray, np.ndarray] | None:
        """The prepared arrays of ``key``, or None (missing, unusable: then recomputed)."""
        if self.disabled:
            return None
        path = self.path(key)
        try:
            data = _read_regular(path, key.max_bytes())
            vertices, indices = _parse(data, key)
        except FileNotFoundError:
            return None
        except OSError as exc:
            if not self._usable_folder(exc):
                return None
            self._drop(path, exc.strerror or str(exc))
            return None
        except BadEntry as exc:
            self._drop(path, str(exc))
            return None
        with contextlib.suppress(OSError):
            os.utime(path, follow_symlinks=False)  # recently used: evicted last
        return vertices, indices

    def put(self, key: CacheKey, vertices: np.ndarray, indices: np.ndarray) -> None:
        if self.disabled:
            return
        buf = io.BytesIO()
        np.savez(buf, identity=np.array(key.identity), vertices=vertices, indices=indices)
        try:
            write_atomic(self.path(key), buf.getvalue())
            self.evict()
        except OSError as exc:
            # The folder may have gone bad; else a full disk, or a folder where the entry
            # goes: the next worker prepares this mesh again.
            self._usable_folder(exc)

    def evict(self) -> None:
        """Delete the least recently used files until the folder is within its bound."""
        entries = []
        try:
            listing = list(os.scandir(self.folder))
        except OSError:
            return
        for entry in listing:
            if not entry.name.endswith(SUFFIX):
                continue
            try:
                st = entry.stat(follow_symlinks=False)
            except OSError:
                continue
            if stat.S_ISREG(st.st_mode):
                entries.append((st.st_mtime_ns, st.st_size, Path(entry.path)))
        total = sum(size for _, size, _ in entries)
        for _, size, path in sorted(entries):
            if total <= self.max_bytes:
                break
            with contextlib.suppress(OSError):
                path.unlink()
            total -= size

    def _drop(self, path: Path, why: str) -> None:
        """Remove an unusable entry (a link or special file itself, never what it names), so
        that the recomputed one can take its place; a folder there is left and skipped."""
        log.info("mesh cache: %s is unusable (%s); recomputed", path.name, why)
        with contextlib.suppress(OSError):
            if not stat.S_ISDIR(os.lstat(path).st_mode):
                path.unlink()

    def _usable_folder(self, exc: OSError) -> bool:
        """After ``exc``: whether the folder still takes files; if not, the cache is off."""
        try:
            ok = os.path.isdir(self.folder) and os.access(self.folder, os.R_OK | os.W_OK | os.X_OK)
        except OSError:
            ok = False
        if not ok:
            self._disable(exc)
        return ok

    def _disable(self, exc: OSError) -> None:
        if not self.disabled:
            self.disabled = exc.strerror or str(exc)
            log.warning(
                "mesh cache folder %s cannot be used (%s): meshes are not cached on disk",
                self.folder,
                self.disabled,
            )


def _read_regular(path: Path, limit: int) -> bytes:
    """The bytes of ``path`` if it is a regular file (not a link, FIFO, folder or device) of at
    most ``limit`` bytes; BadEntry otherwise. Opened non-blocking, so a FIFO cannot hang it."""
    flags = os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise BadEntry("a symbolic link") from None
        if exc.errno in (errno.EISDIR, errno.ENXIO):
            raise BadEntry("not a regular file") from None
        raise
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise BadEntry("not a regular file")
        if st.st_size > limit:
            raise BadEntry(f"{st.st_size} bytes, more than this mesh's {limit}")
        data = f.read(limit + 1)
    if len(data) > limit:
        raise BadEntry(f"more than this mesh's {limit} bytes")
    return data


def _parse(data: bytes, key: CacheKey) -> tuple[np.ndarray, np.ndarray]:
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            infos = archive.infolist()
            if sorted(i.filename for i in infos) != sorted(MEMBERS):
                raise BadEntry("not the arrays a prepared mesh holds")
            if any(i.compress_type != zipfile.ZIP_STORED for i in infos):
                raise BadEntry("compressed")
            identity = _member(archive, "identity.npy", "U", ())
            if str(identity) != key.identity:
                raise BadEntry("made for another mesh or other parameters")
            indices = _member(archive, "indices.npy", "<u4", (key.corners,))
            vertices = _member(archive, "vertices.npy", "<f4", (-key.corners, key.row))
    except (zipfile.BadZipFile, zipfile.LargeZipFile, ValueError, EOFError) as exc:
        if isinstance(exc, BadEntry):
            raise
        raise BadEntry(f"unreadable: {exc}") from None
    rows = len(vertices)
    if not rows and key.corners:
        raise BadEntry(f"no vertex rows for {key.corners} corners")
    if len(indices) and int(indices.max()) >= rows:
        raise BadEntry("an index past the vertex rows")
    material = vertices[:, 6]
    if rows and not (material.min() >= 0 and material.max() < key.materials):
        raise BadEntry("a material id out of range")
    if not np.isfinite(vertices).all():
        raise BadEntry("a value that is not finite")
    if key.row == UV_ROW and rows and not (vertices[:, 9] == 1.0).all():
        raise BadEntry("a UV row without its has-UV flag")
    return vertices, indices


def _member(archive: zipfile.ZipFile, name: str, dtype: str, shape: tuple[int, ...]) -> np.ndarray:
    """One .npy member: its header checked before any of its data is read (the dtype, and the
    shape, where a negative first side -n means any count up to n), then exactly the bytes the
    header implies. The array is read-only (a view of the bytes read)."""
    with archive.open(name) as f:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            got_shape, fortran, got_dtype = np.lib.format.read_array_header_1_0(f)
        elif version == (2, 0):
            got_shape, fortran, got_dtype = np.lib.format.read_array_header_2_0(f)
        else:
            raise BadEntry(f"{name}: .npy version {version}")
        ok_dtype = got_dtype.kind == "U" if dtype == "U" else got_dtype == np.dtype(dtype)
        ok_shape = got_shape == shape or (
            bool(shape)
            and shape[0] < 0
            and len(got_shape) == len(shape)
            and 0 <= got_shape[0] <= -shape[0]
            and got_shape[1:] == shape[1:]
        )
        if not ok_dtype or not ok_shape or fortran or got_dtype.hasobject:
            raise BadEntry(f"{name}: {got_dtype} {got_shape}, not what this mesh implies")
        size = got_dtype.itemsize * int(np.prod(got_shape, dtype=np.int64))
        raw = f.read(size + 1)
    if len(raw) != size:
        raise BadEntry(f"{name}: {len(raw)} bytes of data, not {size}")
    array = np.frombuffer(raw, dtype=got_dtype).reshape(got_shape)
    return array[()] if shape == () else array


_active: list[PreparedMeshCache] = []


def configure(folder: Path | None, max_bytes: int = DEFAULT_MAX_BYTES) -> None:
    """Use ``folder`` for this process's prepared meshes (None: keep nothing on disk)."""
    _active.clear()
    if folder is not None:
        _active.append(PreparedMeshCache(folder, max_bytes))


def active() -> PreparedMeshCache | None:
    return _active[0] if _active else None
