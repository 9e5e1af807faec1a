"""The preset model: defaults, bounds, field paths in errors, the technique discriminator."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from server.preset import Preset, json_path
from server.techniques import REGISTRY


def errors_of(data: dict) -> list[dict]:
    with pytest.raises(ValidationError) as info:
        Preset.model_validate(data)
    return info.value.errors()


def test_defaults_are_a_valid_cel_preset():
    p = Preset()
    assert p.material.technique == "cel"
    assert p.material.params.threshold == 0.5
    assert p.size == (512, 512) and p.edges == [] and p.post == []
    assert p.scene.camera.type == "perspective"
    # Round trip through JSON gives the same preset.
    assert Preset.model_validate_json(p.model_dump_json()) == p


def test_error_names_the_field_path():
    [err] = errors_of({"material": {"technique": "cel", "params": {"threshold": 1.5}}})
    # pydantic puts the union's tag in the location; the JSON path the user wrote has none.
    assert json_path(err["loc"]) == ["material", "params", "threshold"]
    [err] = errors_of({"scene": {"lights": [{"direction": [0, 0, 0]}]}})
    assert err["loc"] == ("scene", "lights", 0, "direction")


def test_unknown_technique_lists_the_known_ones():
    [err] = errors_of({"material": {"technique": "watercolour"}})
    assert err["loc"] == ("material",)
    assert "watercolour" in err["msg"]
    for name in (t.name for t in REGISTRY.values() if t.kind == "material"):
        assert name in err["msg"]


def test_unknown_parameter_is_rejected():
    [err] = errors_of({"material": {"technique": "cel", "params": {"treshold": 0.4}}})
    assert json_path(err["loc"]) == ["material", "params", "treshold"]


def test_colours_accept_hex_and_lists():
    p = Preset.model_validate(
        {
            "scene": {"background": [1, 0.5, 0]},
            "material": {"technique": "cel", "params": {"lit_color": "#ABCDEF"}},
        }
    )
    assert p.scene.background == "#ff8000"
    assert p.material.params.lit_color == "#abcdef"
    [err] = errors_of({"scene": {"background": "red"}})
    assert err["loc"] == ("scene", "background")


def test_size_and_lights_limits():
    assert errors_of({"size": [8, 512]})[0]["loc"] == ("size",)
    lights = [{"direction": [0, 1, 0]}] * 5
    assert errors_of({"scene": {"lights": lights}})[0]["loc"] == ("scene", "lights")


def test_camera_checks():
    assert errors_of(
        {"scene": {"camera": {"type": "perspective", "eye": [0, 0, 0], "target": [0, 0, 0]}}}
    )[0]["loc"][:2] == ("scene", "camera")
    bad_up = {"type": "orthographic", "eye": [0, 5, 0], "target": [0, 0, 0], "up": [0, 1, 0]}
    assert "parallel" in errors_of({"scene": {"camera": bad_up}})[0]["msg"]
    assert errors_of({"scene": {"camera": {"type": "fisheye"}}})[0]["loc"][:2] == (
        "scene",
        "camera",
    )


def test_mesh_source_and_shorthand():
    assert Preset.model_validate({"scene": {"mesh": "builtin:torus"}}).scene.mesh.source == (
        "builtin:torus"
    )
    for bad in ("file:../etc/passwd", "http://x", "builtin:", "upload:zz.obj"):
        assert errors_of({"scene": {"mesh": bad}})[0]["loc"][:2] == ("scene", "mesh")


def test_shader_overrides_are_validated():
    assert errors_of({"shaders": {"../x.frag": "x"}})[0]["loc"] == ("shaders",)
    assert Preset.model_validate({"shaders": {"cel/cel.frag": "#version 330 core\n"}}).shaders


def test_edges_and_post_reject_entries_until_techniques_exist():
    for kind in ("edges", "post"):
        if any(t.kind == kind.rstrip("s") for t in REGISTRY.values()):
            continue
        err = errors_of({kind: [{"technique": "sobel"}]})[0]
        assert err["loc"][0] == kind
        assert "no " in err["msg"]


@pytest.mark.parametrize("name", ["a b", "../x", "x/y", "-lead", "", "a" * 65, "x.json"])
def test_names_are_file_safe(name):
    assert errors_of({"name": name})[0]["loc"] == ("name",)


def test_schema_lists_every_technique_parameter():
    schema = Preset.model_json_schema()
    text = str(schema)
    for tech in REGISTRY.values():
        for field in tech.params.model_fields:
            assert field in text


def test_json_path_drops_only_technique_tags():
    assert json_path(("body", "material", "cel", "params", "x")) == [
        "body",
        "material",
        "params",
        "x",
    ]
    assert json_path(("scene", "cel")) == ["scene", "cel"]
    assert json_path(("material", "params", "cel")) == ["material", "params", "cel"]


def test_error_paths_drop_the_camera_type_tag():
    """The user wrote scene.camera.up; pydantic puts the camera union's tag in between."""
    for camera in ("perspective", "orthographic"):
        [err] = errors_of({"scene": {"camera": {"type": camera, "up": [0, 0, 0]}}})
        assert json_path(err["loc"]) == ["scene", "camera", "up"]
    assert json_path(("body", "scene", "camera", "orthographic", "height")) == [
        "body",
        "scene",
        "camera",
        "height",
    ]
    # A key named like a tag elsewhere stays.
    assert json_path(("scene", "perspective")) == ["scene", "perspective"]


def test_api_error_path_of_a_perspective_camera(client):
    r = client.post(
        "/api/render",
        json={"size": [32, 32], "scene": {"camera": {"type": "perspective", "up": [0, 0, 0]}}},
    )
    assert r.status_code == 422
    assert r.json()["detail"]["errors"][0]["loc"] == ["body", "scene", "camera", "up"]
