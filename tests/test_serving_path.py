"""What serving a render adds around the worker: no thread-pool hand-over for the
routes' dependencies (each costs two thread wake-ups on the way of every request)."""

from __future__ import annotations

import anyio.to_thread
import pytest

from .helpers import TOKEN


@pytest.mark.parametrize(
    ("method", "path", "kwargs"),
    [
        ("post", "/api/render", {"json": {"size": [32, 32]}}),
        ("post", "/api/targets", {"json": {"size": [32, 32]}}),
        ("get", "/api/presets/cel-two-tone-teapot", {}),
        ("get", "/healthz", {}),
        ("put", "/api/presets/serving-path", {"json": {"name": "serving-path"}}),
        ("delete", "/api/presets/serving-path", {}),
    ],
)
def test_no_dependency_runs_in_the_thread_pool(client, monkeypatch, method, path, kwargs):
    if method == "delete":  # its own preset to delete: the cases pass in any order
        made = client.put(path, headers=TOKEN, json={"name": path.rsplit("/", 1)[1]})
        assert made.status_code in (200, 201), made.text
    hops: list[object] = []
    real = anyio.to_thread.run_sync

    async def counting(func, *args, **kw):  # noqa: ANN001, ANN202
        hops.append(func)
        return await real(func, *args, **kw)

    monkeypatch.setattr(anyio.to_thread, "run_sync", counting)
    reply = getattr(client, method)(path, headers=TOKEN, **kwargs)
    assert reply.status_code in (200, 201, 204), reply.text
    assert hops == []
