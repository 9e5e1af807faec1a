"""Prepared meshes on disk: a new GPU cache (as in a restarted worker) finds
them, a corrupt or truncated file is recomputed, the folder stays within its bound."""

from __future__ import annotations

import os

import numpy as np
import pytest

from server.render import gpu_cache
from server.render.gpu_cache import GpuCache
from server.render.meshes import disk_cache
from server.render.meshes.builtin import load_builtin
from server.render.meshes.geometry import prepare
from server.worker.protocol import WorkerConfig
from tests.conftest import make_settings


@pytest.fixture
def store(tmp_path):
    disk_cache.configure(tmp_path / "meshes")
    yield disk_cache.active()
    disk_cache.configure(None)


def buffer_arrays(cache: GpuCache, mesh, normals="auto", crease=30.0):
    buf = cache.mesh_buffer(mesh, normals, crease)
    width = sum(int(part[:-1]) for part in buf.fmt.split())  # 7 floats; 10 with UVs
    vertices = np.frombuffer(buf.vbo.read(), dtype=np.float32).reshape(-1, width)
    return vertices, np.frombuffer(buf.ibo.read(), dtype=np.uint32)


def forbid_preparing(monkeypatch):
    def fail(*args, **kwargs):
        raise AssertionError("prepared again instead of read from disk")

    monkeypatch.setattr(gpu_cache, "prepare", fail)


def test_a_new_gpu_cache_reads_the_prepared_mesh_from_disk(gl_ctx, store, monkeypatch):
    mesh = load_builtin("part", 8)
    first = GpuCache(gl_ctx)
    want = buffer_arrays(first, mesh)
    files = list(store.folder.glob("*.npz"))
    assert len(files) == 1
    first.release()

    forbid_preparing(monkeypatch)
    second = GpuCache(gl_ctx)  # empty in-memory caches, as in a restarted worker
    got = buffer_arrays(second, load_builtin("part", 8))
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    assert second.stats.meshes_uploaded == 1
    second.release()
    assert gl_ctx.error == "GL_NO_ERROR"


def test_the_key_covers_normals_and_the_crease_angle_of_auto_only(gl_ctx, store):
    mesh = load_builtin("cube", 2)
    key = disk_cache.PreparedMeshCache.key
    keys = {key(mesh, "smooth", 30.0), key(mesh, "flat", 30.0), key(mesh, "auto", 30.0)}
    keys |= {key(mesh, "auto", 45.0), key(load_builtin("cube", 3), "auto", 30.0)}
    assert len(keys) == 5
    assert key(mesh, "smooth", 30.0) == key(mesh, "smooth", 60.0)


@pytest.mark.parametrize("damage", ["truncate", "garbage", "empty", "wrong arrays"])
def test_a_damaged_file_is_recomputed_and_rewritten(gl_ctx, store, damage):
    mesh = load_builtin("sphere", 6)
    want = prepare(mesh, "smooth")
    cache = GpuCache(gl_ctx)
    buffer_arrays(cache, mesh, "smooth")
    cache.release()
    (path,) = store.folder.glob("*.npz")
    data = path.read_bytes()
    if damage == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "garbage":
        path.write_bytes(os.urandom(len(data)))
    elif damage == "empty":
        path.write_bytes(b"")
    else:  # readable, but indices pointing past the vertices
        np.savez(path, vertices=want[0][:3], indices=want[1])
    cache = GpuCache(gl_ctx)
    got = buffer_arrays(cache, mesh, "smooth")
    cache.release()
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    again = store.get(store.key(mesh, "smooth", 30.0))
    assert again is not None and np.array_equal(again[1], want[1])


def test_the_folder_is_kept_within_its_bound_oldest_first(tmp_path):
    store = disk_cache.PreparedMeshCache(tmp_path, max_bytes=10**9)
    meshes = [load_builtin("sphere", 16 + i) for i in range(4)]
    keys = [store.key(mesh, "smooth", 30.0) for mesh in meshes]
    for i, (mesh, key) in enumerate(zip(meshes, keys, strict=True)):
        store.put(key, *prepare(mesh, "smooth"))
        os.utime(store.path(key), ns=(10**18 + i, 10**18 + i))
    sizes = [store.path(key).stat().st_size for key in keys]
    assert store.get(keys[0]) is not None  # read: now the most recently used
    store.max_bytes = sizes[0] + sizes[3]
    store.evict()
    assert sorted(p.name for p in tmp_path.glob("*.npz")) == sorted(
        store.path(keys[i]).name for i in (0, 3)
    )


def test_the_worker_gets_the_folder_from_the_settings(tmp_path):
    config = WorkerConfig.from_settings(make_settings(tmp_path, cache_dir=tmp_path / "c"))
    assert config.cache_dir == str(tmp_path / "c")
