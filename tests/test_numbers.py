"""Booleans are not numbers: every numeric field of a preset refuses true/false (pydantic's lax
mode takes true as 1), found by walking full preset documents of every technique."""

from __future__ import annotations

import copy
import json
from collections.abc import Iterator

import pytest
from pydantic import ValidationError

from server.config import REPO_ROOT
from server.preset import Preset, json_path
from server.techniques import REGISTRY

from .conftest import make_settings
from .helpers import ortho_sphere


@pytest.fixture(scope="module")
def app_settings(tmp_path_factory: pytest.TempPathFactory):
    """The API on a generous deadline: an edited shader compiles cold on a shared machine."""
    return make_settings(tmp_path_factory.mktemp("app"), job_deadline_s=30.0)


def documents() -> Iterator[tuple[str, dict]]:
    """A full preset (every field written out) per material technique and camera type, with
    the optional numbers set: mesh detail and custom uniforms; then one per edge and post
    technique."""
    for name, tech in REGISTRY.items():
        if tech.kind != "material":
            continue
        for camera in ({"type": "perspective"}, {"type": "orthographic"}):
            doc = Preset.model_validate(
                {
                    "material": {"technique": name},
                    "scene": {"camera": camera, "mesh": {"source": "builtin:sphere", "detail": 8}},
                    "uniforms": {"u_list": [1.0, 2.0]},
                }
            ).model_dump(mode="json")
            yield f"{name}-{camera['type']}", doc
    for name, tech in REGISTRY.items():  # every edge and post technique, as the one entry
        if tech.kind == "material":
            continue
        key = "edges" if tech.kind == "edge" else "post"
        doc = Preset.model_validate(
            {
                key: [{"technique": name}],
                "scene": {"mesh": {"source": "builtin:sphere", "detail": 8}},
                "uniforms": {"u_list": [1.0, 2.0]},
            }
        ).model_dump(mode="json")
        yield f"{key}-{name}", doc


def number_paths(node: object, path: tuple = ()) -> Iterator[tuple]:
    if isinstance(node, dict):
        for key, value in node.items():
            yield from number_paths(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from number_paths(value, (*path, i))
    elif isinstance(node, int | float) and not isinstance(node, bool):
        yield path


def replaced(doc: dict, path: tuple, value: object) -> dict:
    out = copy.deepcopy(doc)
    node = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return out


@pytest.mark.parametrize("label,doc", [pytest.param(*d, id=d[0]) for d in documents()])
def test_every_number_refuses_booleans(label, doc):
    paths = list(number_paths(doc))
    assert ("size", 0) in paths and ("scene", "camera", "target", 1) in paths
    assert ("scene", "mesh", "detail") in paths and ("uniforms", "u_list", 1) in paths
    assert ("material", "params") in {p[:2] for p in paths}
    Preset.model_validate(doc)  # the document itself is valid
    for path in paths:
        for value in (True, False):
            with pytest.raises(ValidationError) as info:
                Preset.model_validate(replaced(doc, path, value))
            locs = [tuple(json_path(e["loc"])) for e in info.value.errors()]
            # A boolean in a custom uniform's list is reported for the whole value.
            expected = path[:2] if path[0] == "uniforms" else path
            assert expected in locs, (label, path, locs)


def test_booleans_in_colour_lists_and_samples():
    with pytest.raises(ValidationError):
        Preset.model_validate({"scene": {"background": [1, True, 0]}})
    with pytest.raises(ValidationError):
        Preset.model_validate({"samples": True})
    with pytest.raises(ValidationError):
        Preset.model_validate({"scene": {"camera": {"type": "perspective", "fov": "40"}}})
    # Integers stay fine for floats, and integral floats for integers.
    camera = {"type": "perspective", "eye": [0, 1, 4]}
    p = Preset.model_validate({"size": [64.0, 64], "scene": {"camera": camera}})
    assert p.size == (64, 64) and p.scene.camera.eye == (0.0, 1.0, 4.0)


def test_custom_uniforms_take_booleans_only_as_whole_values():
    p = Preset.model_validate({"uniforms": {"u_on": True, "u_gain": 2, "u_dir": [1, 0, 0]}})
    assert p.uniforms == {"u_on": True, "u_gain": 2.0, "u_dir": [1.0, 0.0, 0.0]}
    for bad in ([1, True], [], [1.0] * 17, "1", None, 10**400, [10**400]):
        with pytest.raises(ValidationError) as info:
            Preset.model_validate({"uniforms": {"u_x": bad}})
        assert [e["loc"] for e in info.value.errors()] == [("uniforms", "u_x")]


def test_every_preset_in_the_folder_validates():
    for path in sorted((REPO_ROOT / "presets").glob("*.json")):
        Preset.model_validate_json(path.read_text(encoding="utf-8"))


def test_api_refuses_a_boolean_in_the_camera_target(client):
    body = ortho_sphere({}, size=32).model_dump(mode="json")
    body["scene"]["camera"]["target"] = [0, False, 0]
    r = client.post("/api/render", json=body)
    assert r.status_code == 422
    [err] = r.json()["detail"]["errors"]
    assert err["loc"] == ["body", "scene", "camera", "target", 1]
    assert "boolean" in err["msg"]


def test_api_boolean_uniform_only_where_declared_bool(client):
    source = (REPO_ROOT / "shaders" / "cel" / "cel.frag").read_text()
    edited = source.replace(
        "out vec4 frag_color;",
        "out vec4 frag_color;\nuniform float u_gain;\nuniform bool u_on;",
    ).replace("frag_color = vec4(color", "frag_color = vec4((u_on ? u_gain : 0.0) * color")
    body = ortho_sphere({}, size=32).model_dump(mode="json")
    body["shaders"] = {"cel/cel.frag": edited}
    ok = client.post("/api/render", json={**body, "uniforms": {"u_gain": 1, "u_on": True}})
    assert ok.status_code == 200, ok.text[:300]
    r = client.post("/api/render", json={**body, "uniforms": {"u_gain": True, "u_on": True}})
    assert r.status_code == 422
    assert r.json()["detail"]["error"] == "uniform"
    assert "u_gain" in r.json()["detail"]["message"]
    assert json.dumps(r.json()).count("u_on") == 0
