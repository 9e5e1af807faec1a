"""The REST API through the real render worker, checked field by field."""

from __future__ import annotations

import json

import numpy as np
import trimesh

from server.preset import Preset
from server.render.png import decode_png

from .helpers import TOKEN, ortho_sphere

SMALL = {"size": [64, 64]}


def render(client, body: dict, **params):
    return client.post("/api/render", json=body, params=params)


def test_render_returns_png_with_timings(client):
    r = render(client, SMALL)
    assert r.status_code == 200
    assert r.headers["content-type"] == "image/png"
    img = decode_png(r.content)
    assert img.shape == (64, 64, 3)
    assert float(r.headers["x-render-ms"]) > 0
    built = json.loads(r.headers["x-built"])
    assert set(built) == {
        "programs_compiled",
        "meshes_uploaded",
        "textures_uploaded",
        "framebuffers_created",
    }


def test_same_preset_through_api_equals_in_process_render(client, renderer):
    p = ortho_sphere({"threshold": 0.4}, size=64)
    r = render(client, p.model_dump(mode="json"))
    assert r.status_code == 200
    assert np.array_equal(decode_png(r.content), renderer.render(p).pixels)


def test_parameter_change_rebuilds_nothing_in_the_worker(client):
    base = ortho_sphere({"threshold": 0.3}, size=48).model_dump(mode="json")
    assert render(client, base).status_code == 200
    base["material"]["params"]["threshold"] = 0.7
    r = render(client, base)
    assert json.loads(r.headers["x-built"]) == {
        "programs_compiled": 0,
        "meshes_uploaded": 0,
        "textures_uploaded": 0,
        "framebuffers_created": 0,
    }


def test_invalid_preset_names_the_field(client):
    r = render(client, {"material": {"technique": "cel", "params": {"threshold": 7}}})
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert detail["error"] == "validation"
    assert detail["message"].startswith("body.material.params.threshold: ")
    [err] = detail["errors"]
    assert err["loc"] == ["body", "material", "params", "threshold"]
    assert "less than or equal to 1" in err["msg"]
    assert "input" not in err  # no echo of the submitted preset


def test_unknown_technique_lists_known(client):
    r = render(client, {"material": {"technique": "stippling"}})
    assert r.status_code == 422
    msg = r.json()["detail"]["errors"][0]["msg"]
    assert "stippling" in msg and "cel" in msg and "hatching" in msg


def test_shader_error_is_structured_and_points_at_the_users_line(client):
    source = (client.app.state.settings.shaders_dir / "cel" / "cel.frag").read_text()
    lines = source.splitlines()
    target = next(i for i, line in enumerate(lines) if "float t = key_ndotl();" in line)
    lines[target] = "    float t = key_ndotl() + not_declared;"
    r = render(client, {**SMALL, "shaders": {"cel/cel.frag": "\n".join(lines)}})
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert detail["error"] == "shader"
    first = detail["errors"][0]
    assert first["file"] == "cel/cel.frag"
    assert first["line"] == target + 1
    assert first["stage"] == "fragment"
    assert "not_declared" in first["message"]


def test_missing_include_in_override_is_a_422(client):
    bad = '#version 330 core\n#include "lib/missing.glsl"\nvoid main() {}\n'
    r = render(client, {**SMALL, "shaders": {"cel/cel.frag": bad}})
    assert r.status_code == 422
    [err] = r.json()["detail"]["errors"]
    assert (err["file"], err["line"]) == ("cel/cel.frag", 2)


def test_targets(client):
    for target in ("final", "color", "normal", "depth"):
        assert render(client, SMALL, target=target).status_code == 200
    r = render(client, SMALL, target="stencil")
    assert r.status_code == 422
    [err] = r.json()["detail"]["errors"]
    assert err["loc"] == ["query", "target"]
    assert "normal" in err["msg"]


def test_size_limit_from_settings(client):
    limit = client.app.state.settings.max_size
    r = render(client, {"size": [limit + 16, 64]})
    assert r.status_code == 422
    assert r.json()["detail"]["errors"][0]["loc"][-1] == "size"


def test_json_only(client):
    r = client.post("/api/render", content=b"size=64", headers={"content-type": "text/plain"})
    assert r.status_code in (415, 422)


def test_presets_listing_and_reading(client):
    r = client.get("/api/presets")
    assert r.status_code == 200
    listing = r.json()
    names = [p["name"] for p in listing["presets"]]
    assert "cel-two-tone-teapot" in names and listing["broken"] == {}
    entry = next(p for p in listing["presets"] if p["name"] == "cel-two-tone-teapot")
    assert entry["technique"] == "cel" and entry["image"].endswith(".png")
    preset = client.get("/api/presets/cel-two-tone-teapot").json()
    assert Preset.model_validate(preset).name == "cel-two-tone-teapot"
    png = client.get("/api/presets/cel-two-tone-teapot.png")
    assert png.status_code == 200 and decode_png(png.content).shape == (512, 512, 3)
    assert client.get("/api/presets/nope").status_code == 404


def test_put_and_delete_need_the_token(client):
    body = {**SMALL, "description": "saved by a test"}
    assert client.put("/api/presets/test-save", json=body).status_code == 403
    bad = {"X-Toonlab-Token": "wrong"}
    assert client.put("/api/presets/test-save", json=body, headers=bad).status_code == 403
    r = client.put("/api/presets/test-save", json=body, headers=TOKEN)
    assert r.status_code == 201 and r.json()["name"] == "test-save"
    r = client.put("/api/presets/test-save", json={**body, "name": "other"}, headers=TOKEN)
    assert r.status_code == 200 and r.json()["name"] == "test-save"  # the path's name wins
    folder = client.app.state.settings.presets_dir
    saved = json.loads((folder / "test-save.json").read_text())
    assert saved["description"] == "saved by a test" and saved["size"] == [64, 64]
    assert not [p for p in folder.iterdir() if p.suffix == ".tmp"]  # no temp file left
    assert client.delete("/api/presets/test-save").status_code == 403
    assert client.delete("/api/presets/test-save", headers=TOKEN).status_code == 204
    assert not (folder / "test-save.json").exists()
    assert client.delete("/api/presets/test-save", headers=TOKEN).status_code == 404


def test_invalid_preset_is_not_saved(client):
    r = client.put("/api/presets/broken", json={"size": [1, 1]}, headers=TOKEN)
    assert r.status_code == 422
    assert not (client.app.state.settings.presets_dir / "broken.json").exists()


def test_path_traversal_on_preset_names(client, tmp_path):
    for name in ("..%2F..%2Fetc%2Fpasswd", "..", "a.b", "%2e%2e", "x%00y", "-x", "a%5Cb"):
        for method in ("get", "delete"):
            r = getattr(client, method)(f"/api/presets/{name}", headers=TOKEN)
            # 405: a decoded '/' leaves the presets route and reaches the static files, which
            # only serve GET (and refuse '..' themselves).
            assert r.status_code in (404, 405, 422), (method, name, r.status_code)
        r = client.put(f"/api/presets/{name}", json=SMALL, headers=TOKEN)
        assert r.status_code in (404, 405, 422), (name, r.status_code)
    folder = client.app.state.settings.presets_dir
    assert all(p.suffix == ".json" for p in folder.iterdir())
    assert not (folder.parent / "passwd.json").exists()


def test_host_header_allow_list(client):
    ok = client.get("/healthz", headers={"host": "localhost:8000"})
    assert ok.status_code == 200
    for host in ("127.0.0.1", "[::1]:8000", "LOCALHOST"):
        assert client.get("/healthz", headers={"host": host}).status_code == 200
    for host in ("evil.example", "evil.example:8000", "127.0.0.1.nip.io", "localhost.evil"):
        r = client.get("/healthz", headers={"host": host})
        assert r.status_code == 400, host
        assert "not allowed" in r.text


def test_host_allow_list_applies_to_websockets(client):
    import pytest
    from starlette.websockets import WebSocketDisconnect

    with (
        pytest.raises(WebSocketDisconnect) as info,
        client.websocket_connect("/api/stream", headers={"host": "evil.example"}),
    ):
        pass
    assert info.value.code == 1008 and "Host" in info.value.reason


def test_no_permissive_cors(client):
    r = client.options(
        "/api/render",
        headers={"origin": "http://evil.example", "access-control-request-method": "POST"},
    )
    assert "access-control-allow-origin" not in r.headers
    r = client.get("/api/presets", headers={"origin": "http://evil.example"})
    assert "access-control-allow-origin" not in r.headers


def test_gl_report(client):
    info = client.get("/api/gl").json()
    assert info["renderer"] and info["version"]
    for key in ("max_varying_components", "max_texture_size", "max_samples"):
        assert isinstance(info["limits"][key], int) and info["limits"][key] > 0


def test_techniques_and_schema(client):
    techs = client.get("/api/techniques").json()
    cel = next(t for t in techs["techniques"] if t["name"] == "cel")
    props = cel["params_schema"]["properties"]
    assert props["threshold"]["maximum"] == 1.0 and props["threshold"]["minimum"] == 0.0
    assert props["threshold"]["description"]
    assert set(props["mode"]["enum"]) == {"single", "two_tone", "three_tone", "lake_ramp"}
    assert props["lit_color"]["format"] == "color"
    assert "cel/cel.frag" in cel["shader_files"]
    schema = client.get("/api/schema").json()
    assert {"name", "size", "scene", "material", "edges", "post", "shaders"} <= set(
        schema["properties"]
    )
    assert client.get("/api/techniques/nope").status_code == 404


def test_openapi_docs(client):
    assert client.get("/docs").status_code == 200
    paths = client.get("/openapi.json").json()["paths"]
    for path in (
        "/api/render",
        "/api/presets",
        "/api/presets/{name}",
        "/api/meshes",
        "/api/gl",
        "/api/techniques",
        "/api/schema",
        "/healthz",
    ):
        assert path in paths


def test_index_page_carries_the_token(client):
    r = client.get("/")
    assert r.status_code == 200
    assert 'content="test-token"' in r.text
    import re

    scripts = re.findall(r'<script[^>]+src="([^"]+)"', r.text)
    assert scripts, "the page loads its code as modules"
    for src in scripts:
        module = client.get(src)
        assert module.status_code == 200, src
        assert module.headers["cache-control"] == "no-cache"  # revalidated, never run stale


def test_mesh_upload_then_render(client):
    data = trimesh.creation.icosphere(2).export(file_type="ply")
    url = "/api/meshes?filename=ball.ply"
    octet = {"content-type": "application/octet-stream"}
    assert client.post(url, content=data, headers=octet).status_code == 403
    r = client.post(url, content=data, headers={**octet, **TOKEN})
    assert r.status_code == 201
    info = r.json()
    assert info["source"].startswith("upload:") and info["source"].endswith(".ply")
    assert info["triangles"] == 320 and info["vertices"] == 162
    assert info["source"] in client.get("/api/meshes").json()["uploads"]
    rendered = render(client, {**SMALL, "scene": {"mesh": info["source"]}})
    assert rendered.status_code == 200


def test_mesh_upload_errors(client):
    octet = {"content-type": "application/octet-stream", **TOKEN}
    r = client.post("/api/meshes?filename=x.obj", content=b"this is not a mesh", headers=octet)
    assert r.status_code == 422 and r.json()["detail"]["error"] == "mesh"
    r = client.post("/api/meshes?filename=x.fbx", content=b"x", headers=octet)
    assert r.status_code == 422 and "fbx" in r.json()["detail"]["message"]
    r = client.post(
        "/api/meshes?filename=x.obj",
        content=b"v 0 0 0",
        headers={**TOKEN, "content-type": "application/json"},
    )
    assert r.status_code == 415
    limit = client.app.state.settings.max_upload_bytes
    r = client.post("/api/meshes?filename=big.obj", content=b"#" * (limit + 1), headers=octet)
    assert r.status_code == 413
    r = render(client, {**SMALL, "scene": {"mesh": "file:nothing.obj"}})
    assert r.status_code == 422 and "not found" in r.json()["detail"]["message"]


def _png(w: int, h: int) -> bytes:
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (w, h), (200, 100, 50)).save(buf, format="PNG")
    return buf.getvalue()


def test_image_upload_then_use_as_tone_map(client):
    octet = {"content-type": "application/octet-stream"}
    url = "/api/images?filename=ramp.png"
    assert client.post(url, content=_png(64, 32), headers=octet).status_code == 403
    r = client.post(url, content=_png(64, 32), headers={**octet, **TOKEN})
    assert r.status_code == 201
    info = r.json()
    assert info["image"].startswith("upload:") and (info["width"], info["height"]) == (64, 32)
    assert info["image"] in client.get("/api/images").json()["uploads"]
    body = {
        **SMALL,
        "material": {"technique": "xtoon", "params": {"tone_map": "image", "image": info["image"]}},
    }
    rendered = render(client, body)
    assert rendered.status_code == 200
    # A uniform tone map gives one colour wherever the object is.
    img = decode_png(rendered.content)
    assert [200, 100, 50] in img.reshape(-1, 3).tolist()


def test_bad_image_uploads_are_refused_and_not_kept(client):
    octet = {"content-type": "application/octet-stream", **TOKEN}
    uploads = client.app.state.settings.uploads_dir
    before = set(uploads.iterdir()) if uploads.exists() else set()
    r = client.post("/api/images?filename=x.png", content=b"\x89PNG not really", headers=octet)
    assert r.status_code == 422 and "PNG" in r.json()["detail"]["errors"][0]["msg"]
    r = client.post("/api/images?filename=x.png", content=_png(2048, 4), headers=octet)
    assert r.status_code == 422 and "2048" in r.json()["detail"]["errors"][0]["msg"]
    r = client.post("/api/images?filename=x.jpg", content=b"x", headers=octet)
    assert r.status_code == 422
    assert set(uploads.iterdir()) == before


def test_each_declared_route_is_made_once_on_the_app(client):
    """Routes are declared in tables (routes/table.py) and made on the app's own router: each
    (method, path) once, with its module's tag in the OpenAPI document."""
    from fastapi.routing import APIRoute, APIWebSocketRoute

    app = client.app
    made = [(m, r.path) for r in app.routes if isinstance(r, APIRoute) for m in r.methods]
    assert len(made) == len(set(made))
    assert ("POST", "/api/render") in made and ("DELETE", "/api/presets/{name}") in made
    assert [r.path for r in app.routes if isinstance(r, APIWebSocketRoute)] == ["/api/stream"]
    doc = client.get("/openapi.json").json()["paths"]
    assert doc["/api/render"]["post"]["tags"] == ["render"]
    assert doc["/api/meshes"]["post"]["tags"] == ["meshes"]
    assert doc["/healthz"]["get"]["tags"] == ["system"]
