"""The render worker's failure modes: a runaway shader, a worker killed from outside."""

from __future__ import annotations

import os
import signal
import time

import pytest

from server.config import REPO_ROOT
from server.worker.pool import WorkerPool
from server.worker.protocol import WorkerConfig, WorkerError, WorkerTimeout

from .conftest import make_settings
from .helpers import ortho_sphere
from .worker_jobs import with_test_jobs

# Nested loops of real work. llvmpipe bounds how long loops run (measured: about 0.8 s for a
# 64×64 frame whatever the trip counts), so the frame is made big enough to need ~10 s; on a
# GPU the same shader runs for hours.
RUNAWAY = """
    float t = key_ndotl();
    for (int i = 0; i < 60000; ++i)
        for (int j = 0; j < 60000; ++j)
            t += sin(t * float(j)) * 1e-9;
"""


def runaway_override() -> dict[str, str]:
    source = (REPO_ROOT / "shaders" / "cel" / "cel.frag").read_text()
    assert "    float t = key_ndotl();\n" in source
    return {"cel/cel.frag": source.replace("    float t = key_ndotl();\n", RUNAWAY)}


def test_runaway_shader_gets_504_then_service_continues(fast_client):
    before = fast_client.get("/healthz").json()
    body = ortho_sphere({}, size=256).model_dump(mode="json")
    r = fast_client.post("/api/render", json={**body, "shaders": runaway_override()})
    # A 504 of kind "timeout" comes only from the deadline firing (the shader runs for hours).
    assert r.status_code == 504
    detail = r.json()["detail"]
    assert detail["error"] == "timeout"
    assert "deadline" in detail["message"] and "replaced" in detail["message"]
    after = fast_client.get("/healthz").json()
    assert after["replacements"] == before["replacements"] + 1
    ok = fast_client.post("/api/render", json={"size": [64, 64]})
    assert ok.status_code == 200
    assert fast_client.get("/healthz").json()["worker_pid"] != before["worker_pid"]


def test_worker_killed_from_outside_is_survived(fast_client):
    assert fast_client.post("/api/render", json={"size": [32, 32]}).status_code == 200
    pid = fast_client.get("/healthz").json()["worker_pid"]
    os.kill(pid, signal.SIGKILL)
    time.sleep(0.2)
    r = fast_client.post("/api/render", json={"size": [32, 32]})
    assert r.status_code == 200
    assert fast_client.get("/healthz").json()["worker_pid"] != pid


def test_worker_killed_during_a_job_is_retried_on_a_fresh_one(tmp_path):
    pool = WorkerPool(
        with_test_jobs(WorkerConfig.from_settings(make_settings(tmp_path))), deadline=10
    )
    pool.start()
    try:
        victim = pool.active_pid
        import threading

        killer = threading.Timer(0.5, os.kill, (victim, signal.SIGKILL))
        killer.start()
        reply = pool.call({"op": "sleep", "seconds": 2})  # killed mid-job, retried
        killer.join()
        assert reply["ok"] and pool.active_pid != victim
    finally:
        pool.close()


def test_pool_deadline_and_errors_directly(tmp_path):
    pool = WorkerPool(
        with_test_jobs(WorkerConfig.from_settings(make_settings(tmp_path))),
        deadline=1,
        keep_spare=False,
    )
    pool.start()
    try:
        with pytest.raises(WorkerTimeout):
            pool.call({"op": "sleep", "seconds": 5})
        with pytest.raises(WorkerError) as info:
            pool.call({"op": "nonsense"})
        assert info.value.kind == "bad_job"
        assert pool.call({"op": "gl"})["gl"]["renderer"]
    finally:
        pool.close()


def test_the_web_process_never_loads_gl(tmp_path):
    """Render through the app in a fresh process, then look at what that process mapped: the
    EGL/GL libraries are loaded only where a context is made, which must be the worker."""
    import subprocess
    import sys

    script = f"""
import sys
from pathlib import Path
from fastapi.testclient import TestClient
sys.path.insert(0, {str(REPO_ROOT)!r})
from tests.conftest import make_settings
from server.api.app import create_app
app = create_app(make_settings(Path({str(tmp_path)!r})))
with TestClient(app, base_url="http://127.0.0.1:8000") as c:
    assert c.post("/api/render", json={{"size": [32, 32]}}).status_code == 200
    maps = Path("/proc/self/maps").read_text()
    print("EGL" if "libEGL" in maps or "swrast_dri" in maps or "libGL" in maps else "clean")
"""
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=REPO_ROOT
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "clean"
