"""Shared fixtures: an in-process GL context for render-core tests, a real worker pool, and the
FastAPI app (through its real worker) on a copy of the presets folder."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.config import REPO_ROOT, Settings
from server.pipeline import build_graph
from server.render.gl_context import create_context
from server.render.renderer import Renderer
from server.worker.pool import WorkerPool
from server.worker.protocol import WorkerConfig

SHADERS = REPO_ROOT / "shaders"
PRESETS = REPO_ROOT / "presets"
GOLDEN = REPO_ROOT / "tests" / "golden"


@pytest.fixture(scope="session")
def gl_ctx():
    """One context for the render-core tests (moderngl's own tests do the same)."""
    ctx = create_context()
    yield ctx
    ctx.release()


@pytest.fixture
def renderer(gl_ctx, tmp_path: Path) -> Iterator[Renderer]:
    r = Renderer(gl_ctx, SHADERS, tmp_path / "meshes", tmp_path / "uploads", planner=build_graph)
    yield r
    assert gl_ctx.error == "GL_NO_ERROR"
    r.cache.release()


def make_settings(tmp: Path, **overrides: object) -> Settings:
    presets = tmp / "presets"
    if not presets.exists():
        shutil.copytree(PRESETS, presets)
    values: dict[str, object] = {
        "presets_dir": presets,
        "meshes_dir": tmp / "meshes",
        "uploads_dir": tmp / "uploads",
        "textures_dir": tmp / "textures",
        "cache_dir": tmp / "cache",
        "job_deadline_s": 3.0,
        "token": "test-token",
    }
    values.update(overrides)
    return Settings(**values)  # type: ignore[arg-type]


@pytest.fixture(scope="session")
def worker_pool(tmp_path_factory: pytest.TempPathFactory) -> Iterator[WorkerPool]:
    tmp = tmp_path_factory.mktemp("pool")
    pool = WorkerPool(WorkerConfig.from_settings(make_settings(tmp)), deadline=10.0)
    pool.start()
    yield pool
    pool.close()


@pytest.fixture(scope="module")
def ray_cluster():
    """A local Ray of two CPUs for one test module."""
    ray = pytest.importorskip("ray")
    # The workers import this checkout (the venv may have another one installed).
    ray.init(
        address="local",  # a Ray of its own, whatever else runs here
        num_cpus=2,
        include_dashboard=False,
        runtime_env={"env_vars": {"PYTHONPATH": str(REPO_ROOT)}},
        log_to_driver=False,
    )
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def app_settings(tmp_path_factory: pytest.TempPathFactory) -> Settings:
    return make_settings(tmp_path_factory.mktemp("app"))


@pytest.fixture(scope="module")
def client(app_settings: Settings) -> Iterator[TestClient]:
    from server.api.app import create_app

    app = create_app(app_settings)
    with TestClient(app, base_url="http://127.0.0.1:8000") as c:
        yield c


@pytest.fixture(scope="module")
def fast_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    """The app through a real worker with a 2 s render deadline: for runaway-shader tests."""
    from server.api.app import create_app

    settings = make_settings(tmp_path_factory.mktemp("fast"), job_deadline_s=2.0)
    with TestClient(create_app(settings), base_url="http://127.0.0.1:8000") as c:
        yield c
