"""The mesh cache on disk is a cache: never trusted, never fatal. Each hostile
entry is recomputed (the buffers are the freshly prepared arrays), an unusable folder turns the
cache off with one warning, and a render through the API answers 200 either way."""

from __future__ import annotations

import logging
import os
import shutil
import threading
import tracemalloc
import zipfile

import numpy as np
import pytest
from fastapi.testclient import TestClient

from server.render.gpu_cache import GpuCache
from server.render.meshes import disk_cache
from server.render.meshes.builtin import load_builtin
from server.render.meshes.geometry import prepare
from server.render.png import decode_png
from tests.conftest import make_settings

from .test_mesh_disk_cache import buffer_arrays


@pytest.fixture
def store(tmp_path):
    disk_cache.configure(tmp_path / "meshes")
    yield disk_cache.active()
    disk_cache.configure(None)


def cached_entry(gl_ctx, store, mesh, normals="smooth"):
    """Prepare ``mesh`` once through a GPU cache so that its entry is on disk; its path."""
    cache = GpuCache(gl_ctx)
    buffer_arrays(cache, mesh, normals)
    cache.release()
    return store.path(store.key(mesh, normals, 30.0))


def fresh_arrays(gl_ctx, mesh, normals="smooth"):
    """The buffers a new GPU cache (a restarted worker) makes for ``mesh``."""
    cache = GpuCache(gl_ctx)
    try:
        return buffer_arrays(cache, mesh, normals)
    finally:
        cache.release()


def assert_prepared(got, mesh, normals="smooth"):
    want = prepare(mesh, normals)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


def test_a_folder_in_place_of_an_entry_is_skipped(gl_ctx, store):
    mesh = load_builtin("sphere", 9)
    path = cached_entry(gl_ctx, store, mesh)
    path.unlink()
    (path / "inside").mkdir(parents=True)
    assert_prepared(fresh_arrays(gl_ctx, mesh), mesh)
    assert_prepared(fresh_arrays(gl_ctx, mesh), mesh)  # and again: never fatal
    assert (path / "inside").is_dir()  # not ours to delete


def test_another_meshs_valid_entry_copied_over_is_not_used(gl_ctx, store):
    mesh, other = load_builtin("sphere", 10), load_builtin("sphere", 11)
    path = cached_entry(gl_ctx, store, mesh)
    shutil.copyfile(cached_entry(gl_ctx, store, other), path)
    assert_prepared(fresh_arrays(gl_ctx, mesh), mesh)
    assert store.get(store.key(mesh, "smooth", 30.0)) is not None  # rewritten, its own now


def test_an_entry_with_the_right_identity_but_foreign_arrays_is_not_used(gl_ctx, store):
    mesh, other = load_builtin("sphere", 12), load_builtin("torus", 12)
    path = cached_entry(gl_ctx, store, mesh)
    key = store.key(mesh, "smooth", 30.0)
    vertices, indices = prepare(other, "smooth")
    np.savez(path, identity=np.array(key.identity), vertices=vertices, indices=indices)
    assert_prepared(fresh_arrays(gl_ctx, mesh), mesh)


def _deflated_zeros(path, key, rows):
    """An .npz whose identity is right and whose vertex rows are ``rows`` x 7 float32 zeros,
    deflated (written in chunks: the test itself never holds them)."""
    header = {"descr": "<f4", "fortran_order": False, "shape": (rows, 7)}
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        with archive.open("vertices.npy", "w", force_zip64=True) as f:
            np.lib.format.write_array_header_1_0(f, header)
            chunk = bytes(1 << 20)
            left = rows * 7 * 4
            while left:
                f.write(chunk[: min(left, len(chunk))])
                left -= min(left, len(chunk))
        for name, array in (("identity.npy", np.array(key.identity)), ("indices.npy", None)):
            with archive.open(name, "w") as f:
                data = array if array is not None else np.zeros(key.corners, np.uint32)
                np.lib.format.write_array(f, data)


def test_a_small_deflated_entry_of_zeros_is_not_inflated(gl_ctx, store):
    mesh = load_builtin("sphere", 13)
    path = cached_entry(gl_ctx, store, mesh)
    key = store.key(mesh, "smooth", 30.0)
    _deflated_zeros(path, key, 1 << 22)  # 112 MiB of zeros in about 0.1 MiB
    assert path.stat().st_size < 1 << 20
    tracemalloc.start()
    try:
        assert store.get(key) is None
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 8 << 20  # the file's size, not what it inflates to
    _deflated_zeros(path, key, key.corners)  # the shapes a real entry has: refused too
    assert_prepared(fresh_arrays(gl_ctx, mesh), mesh)


def test_a_fifo_in_place_of_an_entry_does_not_hang_the_render(gl_ctx, store):
    mesh = load_builtin("sphere", 14)
    path = cached_entry(gl_ctx, store, mesh)
    path.unlink()
    os.mkfifo(path)
    key = store.key(mesh, "smooth", 30.0)
    got: list = []
    reader = threading.Thread(target=lambda: got.append(store.get(key)), daemon=True)
    reader.start()
    reader.join(30)
    if reader.is_alive():  # blocked opening the FIFO: release it before failing
        fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
        os.close(fd)
        reader.join(5)
        pytest.fail("reading the cache blocked on a FIFO")
    assert got == [None]
    assert not path.exists() or not path.is_fifo()
    assert_prepared(fresh_arrays(gl_ctx, mesh), mesh)


def test_a_symlinked_entry_is_not_followed(gl_ctx, store, tmp_path):
    mesh = load_builtin("sphere", 15)
    path = cached_entry(gl_ctx, store, mesh)
    outside = tmp_path / "elsewhere.npz"
    shutil.move(path, outside)
    path.symlink_to(outside)
    assert store.get(store.key(mesh, "smooth", 30.0)) is None
    assert_prepared(fresh_arrays(gl_ctx, mesh), mesh)
    assert outside.is_file() and not path.is_symlink()  # the link was replaced, not its target


def test_an_entry_larger_than_its_mesh_allows_is_not_read(gl_ctx, store):
    mesh = load_builtin("sphere", 16)
    path = cached_entry(gl_ctx, store, mesh)
    key = store.key(mesh, "smooth", 30.0)
    with path.open("ab") as f:
        f.truncate(key.max_bytes() + 1)
    assert store.get(key) is None


def test_a_file_in_place_of_the_folder_turns_the_cache_off_with_one_warning(
    gl_ctx, tmp_path, caplog
):
    folder = tmp_path / "meshes"
    disk_cache.configure(folder)
    try:
        mesh = load_builtin("sphere", 17)
        cached_entry(gl_ctx, disk_cache.active(), mesh)
        shutil.rmtree(folder)
        folder.write_bytes(b"not a folder")
        with caplog.at_level(logging.WARNING, logger="toonlab.meshes"):
            for detail in (17, 18, 19):
                assert_prepared(
                    fresh_arrays(gl_ctx, load_builtin("sphere", detail)),
                    mesh=load_builtin("sphere", detail),
                )
        warnings = [r for r in caplog.records if r.name == "toonlab.meshes"]
        assert len(warnings) == 1 and "not cached on disk" in warnings[0].getMessage()
        assert folder.read_bytes() == b"not a folder"
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger="toonlab.meshes"):
            disk_cache.configure(folder)  # a worker starting with the file there
            assert_prepared(fresh_arrays(gl_ctx, mesh), mesh)
        assert len([r for r in caplog.records if r.name == "toonlab.meshes"]) == 1
    finally:
        disk_cache.configure(None)


def test_the_api_renders_through_a_broken_cache(tmp_path):
    """Through the real worker: an entry that is a folder, then the folder a file."""
    from server.api.app import create_app

    settings = make_settings(tmp_path)
    body = {"size": [48, 48], "scene": {"mesh": {"source": "builtin:sphere", "detail": 21}}}
    with TestClient(create_app(settings), base_url="http://127.0.0.1:8000") as client:
        first = client.post("/api/render", json=body)
        assert first.status_code == 200
        entries = list((settings.cache_dir / "meshes").glob("*.npz"))
        assert entries
    for entry in entries:  # a restarted server: its worker reads the disk again
        entry.unlink()
        entry.mkdir()
    with TestClient(create_app(settings), base_url="http://127.0.0.1:8000") as client:
        again = client.post("/api/render", json=body)
        assert again.status_code == 200, again.text
        assert np.array_equal(decode_png(again.content), decode_png(first.content))
        shutil.rmtree(settings.cache_dir / "meshes")
        (settings.cache_dir / "meshes").write_bytes(b"")
        other = {**body, "scene": {"mesh": {"source": "builtin:torus", "detail": 21}}}
        assert client.post("/api/render", json=other).status_code == 200
