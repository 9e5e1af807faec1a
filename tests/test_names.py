"""Names mean what they say: every name and path pattern matches the whole string (Python's '$'
also matches before a final newline), control characters never pass, and lengths are bounded
below what the OS refuses (its "file name too long" is no message for a user)."""

from __future__ import annotations

import os

import pytest
from fastapi import HTTPException
from pydantic import ValidationError

from server.api.uploads import upload_suffix
from server.preset import Preset, json_path
from server.preset_store import PresetNameError, PresetStore
from server.render.image_refs import check_image_ref
from server.render.shader_source import (
    ShaderFiles,
    SourceError,
    assemble,
    check_shader_path,
)

from .helpers import TOKEN

# A trailing newline (what '$' lets through), NUL, and other control characters.
TAILS = ["\n", "\x00", "\r", "\t", "\x1b", "\x7f"]


def error_locs(data: dict) -> list[list]:
    with pytest.raises(ValidationError) as info:
        Preset.model_validate(data)
    return [json_path(e["loc"]) for e in info.value.errors()]


@pytest.mark.parametrize("tail", TAILS)
def test_preset_names_refuse_control_characters(tail, tmp_path):
    assert error_locs({"name": "nl" + tail}) == [["name"]]
    with pytest.raises(PresetNameError):
        PresetStore(tmp_path).path("nl" + tail)
    with pytest.raises(PresetNameError):
        PresetStore(tmp_path).path("n" + tail + "l")


@pytest.mark.parametrize("tail", TAILS)
def test_shader_paths_refuse_control_characters(tail):
    for path in ("cel/cel.frag" + tail, "cel/cel" + tail + ".frag", tail + "cel/cel.frag"):
        with pytest.raises(ValueError):
            check_shader_path(path)
    assert error_locs({"shaders": {"cel/cel.frag" + tail: "void main() {}"}}) == [["shaders"]]


@pytest.mark.parametrize("tail", TAILS)
def test_mesh_sources_refuse_control_characters(tail):
    for source in ("builtin:sphere", "file:part.obj", "upload:" + "0" * 32 + ".obj"):
        assert error_locs({"scene": {"mesh": source + tail}}) == [["scene", "mesh", "source"]]


@pytest.mark.parametrize("tail", TAILS)
def test_image_refs_refuse_control_characters(tail):
    for ref in ("file:tone.png", "upload:" + "0" * 32 + ".png"):
        with pytest.raises(ValueError):
            check_image_ref(ref + tail)
    params = {"tone_map": "image", "image": "file:tone.png" + tail}
    locs = error_locs({"material": {"technique": "xtoon", "params": params}})
    assert ["material", "params", "image"] in locs


@pytest.mark.parametrize("tail", TAILS)
def test_uniform_names_and_colours_refuse_control_characters(tail):
    assert error_locs({"uniforms": {"u_gain" + tail: 1.0}}) == [["uniforms"]]
    assert error_locs({"scene": {"background": "#ffffff" + tail}}) == [["scene", "background"]]


@pytest.mark.parametrize("tail", TAILS)
def test_upload_file_names_refuse_control_characters(tail):
    assert upload_suffix("part.obj", ("obj",)) == "obj"
    with pytest.raises(HTTPException) as info:
        upload_suffix("part.obj" + tail, ("obj",))
    assert info.value.status_code == 422 and info.value.detail["error"] == "filename"


def test_long_names_are_refused_by_the_pattern():
    assert error_locs({"scene": {"mesh": "file:" + "a" * 5000 + ".obj"}}) == [
        ["scene", "mesh", "source"]
    ]
    assert error_locs({"scene": {"mesh": "builtin:" + "a" * 5000}}) == [["scene", "mesh", "source"]]
    Preset.model_validate({"scene": {"mesh": "file:" + "a" * 124 + ".obj"}})  # 128: the limit
    with pytest.raises(ValueError) as info:
        check_shader_path("a/" * 2000 + "x.frag")
    assert len(str(info.value)) < 400  # the 4 kB path is not echoed whole
    with pytest.raises(ValueError):
        check_shader_path("a" * 65 + ".glsl")  # one name of more than 64 characters
    with pytest.raises(ValueError):
        check_shader_path("a/" * 8 + "x.glsl")  # nine parts
    assert check_shader_path("a" * 64 + "/" + "b" * 64 + ".glsl")


def test_long_include_is_a_source_error(tmp_path):
    (tmp_path / "a.frag").write_text('#version 330 core\n#include "' + "x" * 300 + '.glsl"\n')
    with pytest.raises(SourceError) as info:
        assemble(ShaderFiles(tmp_path), "a.frag", "fragment")
    assert (info.value.file, info.value.line) == ("a.frag", 2)
    assert "invalid shader path" in info.value.message


def test_unreadable_shader_files_are_source_errors(tmp_path):
    """Any OSError reading a file is caught: here a loop of links (ELOOP), a name too long for
    the OS (reached past the pattern), and bytes that are not UTF-8."""
    lib = tmp_path / "lib"
    lib.mkdir()
    os.symlink("loop.glsl", lib / "loop.glsl")
    (lib / "latin.glsl").write_bytes(b"// caf\xe9\n")
    (tmp_path / "a.frag").write_text('#version 330 core\n\n#include "lib/loop.glsl"\n')
    (tmp_path / "b.frag").write_text('#version 330 core\n#include "lib/latin.glsl"\n')
    files = ShaderFiles(tmp_path)
    with pytest.raises(SourceError) as info:
        assemble(files, "a.frag", "fragment")
    err = info.value
    assert (err.file, err.line) == ("a.frag", 3)
    assert "lib/loop.glsl" in err.message and "cannot be read" in err.message
    assert str(tmp_path) not in err.message
    with pytest.raises(SourceError, match="not UTF-8"):
        assemble(files, "b.frag", "fragment")
    with pytest.raises(SourceError) as info:
        assemble(files, "x" * 300 + ".frag", "fragment")
    assert "cannot be read" in info.value.message and str(tmp_path) not in info.value.message


def test_api_refuses_a_preset_name_with_a_newline(client):
    folder = client.app.state.settings.presets_dir
    before = sorted(p.name for p in folder.iterdir())
    for name in ("nl%0A", "nl%00", "nl%0D", "nl%09x"):
        r = client.put(f"/api/presets/{name}", json={"size": [64, 64]}, headers=TOKEN)
        assert r.status_code == 422, (name, r.status_code)
        detail = r.json()["detail"]
        assert detail["error"] == "validation" and detail["errors"][0]["loc"] == ["path", "name"]
        assert client.get(f"/api/presets/{name}").status_code == 422
    assert sorted(p.name for p in folder.iterdir()) == before


def test_api_refuses_a_shader_override_key_with_a_newline(client):
    body = {"size": [32, 32], "shaders": {"cel/cel.frag\n": "#version 330 core\n"}}
    r = client.post("/api/render", json=body)
    assert r.status_code == 422
    [err] = r.json()["detail"]["errors"]
    assert err["loc"] == ["body", "shaders"] and "cel/cel.frag\\n" in err["msg"]


def test_api_long_names_are_422s_without_server_paths(client):
    settings = client.app.state.settings
    cases = [
        ({"scene": {"mesh": "file:" + "a" * 5000 + ".obj"}}, ["body", "scene", "mesh", "source"]),
        ({"shaders": {"a/" * 2000 + "x.frag": "x"}}, ["body", "shaders"]),
    ]
    for changes, loc in cases:
        r = client.post("/api/render", json={"size": [32, 32], **changes})
        assert r.status_code == 422, r.text[:200]
        assert r.json()["detail"]["errors"][0]["loc"] == loc
    include = '#version 330 core\n#include "' + "a" * 300 + '.glsl"\nvoid main() {}\n'
    r = client.post("/api/render", json={"size": [32, 32], "shaders": {"cel/cel.frag": include}})
    assert r.status_code == 422
    [err] = r.json()["detail"]["errors"]
    assert (err["file"], err["line"]) == ("cel/cel.frag", 2)
    for folder in (settings.presets_dir, settings.meshes_dir, settings.shaders_dir):
        assert str(folder.parent) not in r.text
