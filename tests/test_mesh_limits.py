"""Every built-in renders at its largest allowed detail, through the worker, within the default
deadline; one step beyond it is a 422-kind mesh error, not a 504."""

from __future__ import annotations

import pytest

from server.config import Settings
from server.render.meshes.builtin import BUILTIN_MESHES, MAX_DETAIL
from server.worker.protocol import WorkerError

DEADLINE = Settings.model_fields["job_deadline_s"].default  # the default 5 s


def job(name: str, detail: int, normals: str = "smooth") -> dict:
    mesh = {"source": f"builtin:{name}", "detail": detail, "normals": normals}
    preset = {"name": "limit", "size": [256, 256], "samples": 8, "scene": {"mesh": mesh}}
    return {"op": "render", "preset": preset}


def test_every_builtin_has_a_maximum():
    assert set(MAX_DETAIL) == set(BUILTIN_MESHES)


@pytest.mark.parametrize("name", sorted(BUILTIN_MESHES))
def test_builtin_renders_at_its_maximum_detail(worker_pool, name):
    reply = worker_pool.call(job(name, MAX_DETAIL[name], "auto"), deadline=DEADLINE)
    assert reply["ok"] and reply["png"].startswith(b"\x89PNG")
    assert (reply["width"], reply["height"]) == (256, 256)


@pytest.mark.parametrize("name", sorted(BUILTIN_MESHES))
def test_beyond_the_maximum_is_a_mesh_error(worker_pool, name):
    if MAX_DETAIL[name] >= 512:
        pytest.skip("the schema's own bound (512) is the limit")
    with pytest.raises(WorkerError) as err:
        worker_pool.call(job(name, MAX_DETAIL[name] + 1), deadline=DEADLINE)
    # The preset schema refuses it first (scene.mesh.detail); the builder would as a mesh error.
    assert err.value.kind == "preset"
    assert f"at most {MAX_DETAIL[name]}" in str(err.value.detail)


@pytest.mark.parametrize("name", sorted(MAX_DETAIL))
def test_the_preset_schema_refuses_a_detail_over_the_builtins_maximum(name: str) -> None:
    from pydantic import ValidationError

    from server.preset import Preset

    cap = MAX_DETAIL[name]
    Preset.model_validate({"scene": {"mesh": {"source": f"builtin:{name}", "detail": cap}}})
    with pytest.raises(ValidationError) as info:
        Preset.model_validate({"scene": {"mesh": {"source": f"builtin:{name}", "detail": cap + 1}}})
    (error,) = info.value.errors()
    assert error["loc"] == ("scene", "mesh", "detail")
    assert f"at most {cap}" in error["msg"] or f"less than or equal to {cap}" in error["msg"]
