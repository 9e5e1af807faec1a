"""The REST boundary: no 500 and no server path in any answer, one
error shape everywhere and an OpenAPI that documents it, OPTIONS, and a cap on JSON bodies."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.api.app import create_app
from server.worker.protocol import WorkerError

from .conftest import make_settings
from .helpers import TOKEN

BASE_URL = "http://127.0.0.1:8000"


def error_of(r, status: int, kind: str | None = None) -> dict:
    """The body of an error answer, checked against the one documented shape."""
    assert r.status_code == status, r.text
    assert r.headers["content-type"] == "application/json"
    body = r.json()
    assert set(body) == {"detail"} and isinstance(body["detail"], dict), r.text
    detail = body["detail"]
    assert set(detail) <= {"error", "message", "errors"}, r.text
    assert isinstance(detail["error"], str) and isinstance(detail["message"], str), r.text
    assert all(isinstance(e, dict) for e in detail.get("errors", [])), r.text
    if kind is not None:
        assert detail["error"] == kind, r.text
    return detail


def no_server_paths(r, *folders: Path) -> None:
    for folder in (*folders, Path(__file__).resolve().parent.parent):
        assert str(folder) not in r.text and str(folder.resolve()) not in r.text, r.text
    assert "/tmp/" not in r.text and "/work/" not in r.text, r.text


# -- item 1: no 500, no paths ----------------------------------------------------------------


def test_a_256_character_shader_name_is_a_422_naming_the_path(client, app_settings):
    r = client.get("/api/shaders/" + "a" * 256 + ".frag")
    detail = error_of(r, 422, "validation")
    assert detail["errors"][0]["loc"] == ["path", "path"]
    assert "pattern" in detail["errors"][0]["msg"]  # at most 64 characters a part
    no_server_paths(r, app_settings.shaders_dir)


def test_a_4_kb_shader_path_is_a_422_naming_the_path(client, app_settings):
    r = client.get("/api/shaders/" + "/".join(["abcdefg"] * 512) + ".frag")
    detail = error_of(r, 422, "validation")
    assert detail["errors"][0]["loc"] == ["path", "path"]
    no_server_paths(r, app_settings.shaders_dir)


def test_a_shader_file_that_is_not_utf8_is_a_409(tmp_path):
    shaders = tmp_path / "shaders"
    shaders.mkdir()
    (shaders / "latin1.glsl").write_bytes("// caf\xe9\n".encode("latin-1"))
    # Not entered: no worker is needed to read a shader file.
    app = create_app(make_settings(tmp_path, shaders_dir=shaders))
    r = TestClient(app, base_url=BASE_URL).get("/api/shaders/latin1.glsl")
    detail = error_of(r, 409, "broken_file")
    assert detail["message"] == "shader file 'latin1.glsl' is not UTF-8 text"


def test_a_5000_character_mesh_file_name_is_a_422_naming_the_source(client, app_settings):
    body = {"size": [32, 32], "scene": {"mesh": {"source": "file:" + "m" * 5000 + ".obj"}}}
    r = client.post("/api/render", json=body)
    detail = error_of(r, 422)
    assert [e["loc"] for e in detail["errors"]] == [["body", "scene", "mesh", "source"]]
    no_server_paths(r, app_settings.meshes_dir)


def test_a_missing_mesh_file_names_no_server_folder(client, app_settings):
    r = client.post(
        "/api/render", json={"size": [32, 32], "scene": {"mesh": {"source": "file:x.obj"}}}
    )
    detail = error_of(r, 422, "mesh")
    assert "not found" in detail["message"]
    no_server_paths(r, app_settings.meshes_dir)


@pytest.mark.parametrize(
    ("name", "content", "kind", "words"),
    [
        ("not-utf8", b'{"name": "\xff"}', "broken_file", "is not UTF-8 text"),
        ("latin1", '{"description": "caf\xe9"}'.encode("latin-1"), "broken_file", "UTF-8"),
        ("a-directory", None, "broken_file", "a-directory.json is a folder, not a file"),
    ],
)
def test_unreadable_preset_files_are_409_and_the_listing_still_answers(
    client, app_settings, name, content, kind, words
):
    path = app_settings.presets_dir / f"{name}.json"
    if content is None:
        path.mkdir()
    else:
        path.write_bytes(content)
    try:
        r = client.get(f"/api/presets/{name}")
        detail = error_of(r, 409, kind)
        assert words in " ".join([detail["message"], *(e["msg"] for e in detail["errors"])])
        no_server_paths(r, app_settings.presets_dir)
        listing = client.get("/api/presets")
        assert listing.status_code == 200
        no_server_paths(listing, app_settings.presets_dir)
        if content is not None:
            assert name in listing.json()["broken"]
        png = client.get(f"/api/presets/{name}.png")
        error_of(png, 409, kind)
    finally:
        path.rmdir() if content is None else path.unlink()


def test_saving_or_deleting_over_a_directory_is_a_409(client, app_settings):
    path = app_settings.presets_dir / "dir-preset.json"
    path.mkdir()
    try:
        put = client.put("/api/presets/dir-preset", json={"size": [32, 32]}, headers=TOKEN)
        assert "dir-preset.json cannot be written" in error_of(put, 409, "unusable_file")["message"]
        delete = client.delete("/api/presets/dir-preset", headers=TOKEN)
        assert "cannot be deleted" in error_of(delete, 409, "unusable_file")["message"]
        no_server_paths(put, app_settings.presets_dir)
        no_server_paths(delete, app_settings.presets_dir)
    finally:
        path.rmdir()


def test_an_unexpected_exception_is_a_generic_500_without_paths(client, monkeypatch):
    def broken(*args, **kwargs):
        raise OSError(5, "Input/output error", "/srv/secret/presets/x.json")

    monkeypatch.setattr(client.app.state.store, "load_all", broken)
    # Not entered: the app is already started; this client only reports the 500 as an answer.
    raw = TestClient(client.app, base_url=BASE_URL, raise_server_exceptions=False)
    r = raw.get("/api/presets")
    detail = error_of(r, 500, "internal")
    assert detail["message"] == "unexpected server error; the server's log has the details"
    assert "secret" not in r.text


def test_a_worker_bug_is_a_generic_500_and_user_errors_keep_their_text():
    from server.api.errors import http_error

    bug = http_error(WorkerError("internal", "OSError: [Errno 36] File name too long: '/a/b/c'"))
    assert bug.status_code == 500 and "/a/b" not in str(bug.detail)
    mesh = http_error(WorkerError("mesh", "mesh 'file:x.obj' not found in /srv/toonlab/meshes"))
    assert mesh.status_code == 422
    assert mesh.detail == {"error": "mesh", "message": "mesh 'file:x.obj' not found in meshes"}


def test_scrub_makes_paths_relative_to_the_configured_folders(tmp_path):
    from server.api.errors import scrub

    shaders = tmp_path / "shaders"
    text = f"cannot read {shaders}/cel/cel.frag in {shaders}, nor /etc/x/passwd; keep a/b and n/l"
    assert (
        scrub(text, [shaders])
        == "cannot read cel/cel.frag in shaders, nor passwd; keep a/b and n/l"
    )
    assert scrub({"errors": [{"msg": "/usr/lib/x.so"}], "n": 1}) == {
        "errors": [{"msg": "x.so"}],
        "n": 1,
    }


# -- item 9: one error shape, documented; OPTIONS ------------------------------------------------


def test_request_validation_errors_have_the_one_shape(client):
    r = client.post("/api/render", json={"size": "big"})
    detail = error_of(r, 422, "validation")
    assert detail["message"].startswith("body.size: ")
    assert detail["errors"][0]["loc"] == ["body", "size"]
    assert "input" not in detail["errors"][0]


@pytest.mark.parametrize(
    ("method", "url", "kwargs", "status", "kind"),
    [
        ("get", "/api/no-such-thing", {}, 404, "not_found"),
        ("get", "/api/presets/no-such-preset", {}, 404, "not_found"),
        ("put", "/api/presets/x", {"json": {}}, 403, "token"),
        (
            "post",
            "/api/render",
            {"content": b"{}", "headers": {"content-type": "text/plain"}},
            415,
            "content_type",
        ),
        (
            "post",
            "/api/render",
            {"content": b'{"size": "\xff"}', "headers": {"content-type": "application/json"}},
            400,
            "bad_request",
        ),
        ("get", "/api/techniques/stippling", {}, 404, "not_found"),
        ("get", "/api/techniques/Not-A-Name", {}, 422, "validation"),
        ("get", "/api/presets/bad%0A", {}, 422, "validation"),
    ],
)
def test_every_error_has_the_one_shape(client, method, url, kwargs, status, kind):
    error_of(getattr(client, method)(url, **kwargs), status, kind)


def test_405_keeps_allow_and_options_answers_it(client):
    r = client.delete("/api/schema")
    error_of(r, 405, "method_not_allowed")
    assert r.headers["allow"] == "GET"
    for url, methods in (
        ("/api/presets/x", {"GET", "PUT", "DELETE"}),
        ("/api/render", {"POST"}),
        ("/api/meshes", {"GET", "POST"}),
        ("/index.html", {"GET", "HEAD"}),  # the static files
        ("/api/presets/x.png", {"GET", "PUT", "DELETE"}),
    ):
        r = client.options(url)
        assert r.status_code == 204, (url, r.text)
        allowed = {m.strip() for m in r.headers["allow"].split(",")}
        assert methods | {"OPTIONS"} <= allowed, (url, allowed)


EXPECTED_STATUSES = {
    ("post", "/api/render"): {"200", "400", "413", "415", "422", "502", "503", "504"},
    ("get", "/api/presets/{name}.png"): {"200", "404", "409", "422", "502", "503", "504"},
    ("get", "/api/presets/{name}"): {"200", "404", "409", "422"},
    ("put", "/api/presets/{name}"): {
        *("200", "201", "400", "403", "409", "413", "415", "422", "507"),
    },
    ("delete", "/api/presets/{name}"): {"204", "403", "404", "409", "422"},
    ("post", "/api/meshes"): {"201", "403", "409", "413", "415", "422", "502", "503", "504", "507"},
    ("post", "/api/images"): {"201", "403", "409", "413", "415", "422", "502", "503", "504", "507"},
    ("get", "/api/shaders/{path}"): {"200", "404", "409", "422"},
    ("get", "/api/gl"): {"200", "502", "503", "504"},
    ("get", "/api/techniques/{name}"): {"200", "404", "422"},
}


def test_the_openapi_documents_each_status_with_the_error_model(client):
    doc = client.get("/openapi.json").json()
    assert "HTTPValidationError" not in doc["components"]["schemas"]
    for (method, path), statuses in EXPECTED_STATUSES.items():
        responses = doc["paths"][path][method]["responses"]
        assert set(responses) == statuses, (method, path)
        for status in statuses:
            if int(status) >= 400:
                content = responses[status]["content"]
                assert list(content) == ["application/json"], (method, path, status)
                assert content["application/json"]["schema"] == {
                    "$ref": "#/components/schemas/ErrorBody"
                }


def test_path_parameters_carry_their_pattern(client):
    doc = client.get("/openapi.json").json()
    for path, ops in doc["paths"].items():
        for op in ops.values():
            for param in op.get("parameters", []):
                if param["in"] == "path":
                    pattern = param["schema"].get("pattern")
                    assert pattern and pattern.startswith("^") and pattern.endswith("$"), path
                    re.compile(pattern)


# -- item 10: a cap on JSON bodies ---------------------------------------------------------------


@pytest.fixture(scope="module")
def capped(tmp_path_factory: pytest.TempPathFactory) -> TestClient:
    # Not entered: nothing here reaches the worker, so none is started.
    settings = make_settings(tmp_path_factory.mktemp("capped"), max_json_bytes=4096)
    return TestClient(create_app(settings), base_url=BASE_URL)


def test_a_json_body_over_the_limit_is_a_413_from_its_length(capped):
    r = capped.post("/api/render", json={"description": "x" * 5000})
    assert "4096 bytes" in error_of(r, 413, "too_large")["message"]


def test_a_chunked_json_body_over_the_limit_is_a_413_while_it_streams(capped):
    sent = []

    def chunks():
        for _ in range(64):
            sent.append(1)
            yield b" " * 1024

    r = capped.post("/api/render", content=chunks(), headers={"content-type": "application/json"})
    error_of(r, 413, "too_large")
    assert "content-length" not in r.request.headers


def test_a_body_without_a_content_type_is_capped_too(capped):
    r = capped.put("/api/presets/x", content=b" " * 5000, headers={**TOKEN, "content-type": ""})
    error_of(r, 413, "too_large")


def test_a_json_body_under_the_limit_is_read(capped):
    r = capped.post("/api/render", json={"size": "big"})
    error_of(r, 422, "validation")


def test_uploads_keep_their_own_limit(capped):
    # 8 kB of octet-stream, past the JSON cap: the upload route's own checks answer.
    r = capped.post(
        "/api/meshes",
        params={"filename": "x.fbx"},
        content=b"\0" * 8192,
        headers={**TOKEN, "content-type": "application/octet-stream"},
    )
    assert "unsupported format" in error_of(r, 422, "format")["message"]
