"""glTF uploads through the API and the worker: compressed twins upload and render
as their plain file does, refusals are 422s naming the file's problem, the answer says what was
read, and scene.mesh.up turns a Z-up model upright."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from server.config import REPO_ROOT
from tests.helpers import TOKEN
from tests.test_gltf_reader import glb_with

FIXTURES = Path(__file__).parent / "fixtures" / "gltf"
OCTET = {"content-type": "application/octet-stream", **TOKEN}
PRESET = json.loads((REPO_ROOT / "presets" / "ink-explicit-edges-part.json").read_text())


def upload(client, name: str, as_name: str | None = None):
    data = (FIXTURES / name).read_bytes()
    return client.post(f"/api/meshes?filename={as_name or name}", content=data, headers=OCTET)


def render(client, source: str, up: str = "y", size: int = 160) -> np.ndarray:
    body = json.loads(json.dumps(PRESET))
    body["size"] = [size, size]
    body["scene"]["mesh"].update({"source": source, "up": up, "rotation": [20.0, 30.0, 0.0]})
    r = client.post("/api/render", json=body)
    assert r.status_code == 200, r.text
    return np.asarray(Image.open(io.BytesIO(r.content)).convert("RGB"), dtype=np.int16)


def differing(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of pixels off by more than 8/255 in a channel (regress's rule)."""
    return float((np.abs(a - b).max(axis=2) > 8).mean())


def test_the_answer_says_what_was_read(client):
    r = upload(client, "torus-draco.glb")
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["source"].startswith("upload:") and body["source"].endswith(".glb")
    assert body["filename"] == "torus-draco.glb"
    assert body["triangles"] == 1024 and body["vertices"] == 512
    assert body["materials"] == ["red", "blue"]
    assert body["extensions"] == {"decoded": ["KHR_draco_mesh_compression"], "ignored": []}
    assert np.allclose(body["bounds"]["min"], [-1.4, -0.4, -1.4], atol=1e-3)
    assert np.allclose(body["bounds"]["max"], [1.4, 0.4, 1.4], atol=1e-3)
    coated = upload(client, "cube-clearcoat-used.glb").json()
    assert coated["extensions"] == {"decoded": [], "ignored": ["KHR_materials_clearcoat"]}


def test_draco_and_meshopt_render_as_their_plain_twin(client):
    sources = {
        n: upload(client, n).json()["source"]
        for n in ("torus-plain.glb", "torus-draco.glb", "torus-meshopt.glb")
    }
    edges = {
        n: client.get("/api/meshes/edges", params={"source": s}).json() for n, s in sources.items()
    }
    plain = edges["torus-plain.glb"]
    assert plain["triangles"] == 1024 and plain["edges"]["material"] == 32
    for name in ("torus-draco.glb", "torus-meshopt.glb"):
        assert edges[name]["triangles"] == plain["triangles"]
        assert edges[name]["edges"] == plain["edges"], name
    images = {n: render(client, s) for n, s in sources.items()}
    background = np.array([0xE9, 0xE4, 0xD8])
    drawn = (np.abs(images["torus-plain.glb"] - background).max(axis=2) > 8).mean()
    assert drawn > 0.2  # the torus is there
    for name in ("torus-draco.glb", "torus-meshopt.glb"):
        assert differing(images[name], images["torus-plain.glb"]) < 0.005, name


def test_an_external_buffer_uploaded_alone_is_a_422_naming_it(client):
    r = upload(client, "torus-external.gltf")
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert detail["error"] == "mesh"
    assert "'torus-external.bin'" in detail["message"] and "GLB" in detail["message"]
    assert "NoneType" not in detail["message"]


@pytest.mark.parametrize(
    ("name", "extension"),
    [("cube-instancing-required.glb", "EXT_mesh_gpu_instancing")],
)
def test_a_required_extension_toonlab_lacks_is_a_422_naming_it(client, name, extension):
    r = upload(client, name)
    assert r.status_code == 422
    assert extension in r.json()["detail"]["message"]
    listed = client.get("/api/meshes").json()["uploads"]
    assert not any(name.startswith("upload:") and "instancing" in name for name in listed)


@pytest.mark.parametrize("name", ["chair.fbx", "scene.blend", "models.zip"])
def test_other_formats_name_what_works(client, name):
    r = client.post(f"/api/meshes?filename={name}", content=b"x" * 64, headers=OCTET)
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert detail["error"] == "format"
    assert detail["message"].startswith(f"unsupported format '{name.split('.')[1]}': this is ")
    assert "obj, ply, stl, glb, gltf" in detail["message"]
    assert "export the model as GLB" in detail["message"]


def test_a_zip_named_glb_is_named_a_zip(client):
    data = b"PK\x03\x04" + bytes(200)
    r = client.post("/api/meshes?filename=model.glb", content=data, headers=OCTET)
    assert r.status_code == 422
    assert r.json()["detail"]["message"].startswith("this is a ZIP archive, not a GLB file")


def test_up_z_turns_the_pyramid_upright(client):
    source = upload(client, "pyramid-z-up.glb").json()["source"]
    as_is, upright = render(client, source, "y"), render(client, source, "z")
    assert differing(as_is, upright) > 0.05
    # Upright, the apex points up the image: the drawn pixels' top row is near the middle
    # column (a pyramid's tip), its bottom rows wide (the base).
    background = np.array([0xE9, 0xE4, 0xD8])
    ink = np.abs(upright - background).max(axis=2) > 8
    rows = np.flatnonzero(ink.any(axis=1))
    top, bottom = ink[rows[0] + 2], ink[rows[-1] - 2]
    assert top.sum() < bottom.sum() / 3


def test_up_is_in_the_schema_and_checked(client):
    schema = client.get("/api/schema").json()
    up = schema["$defs"]["MeshSpec"]["properties"]["up"]
    assert up["enum"] == ["y", "z"] and up["default"] == "y"
    assert "z (many scans and CAD exports)" in up["description"]
    body = json.loads(json.dumps(PRESET))
    body["size"] = [64, 64]
    body["scene"]["mesh"]["up"] = "x"
    r = client.post("/api/render", json=body)
    assert r.status_code == 422
    locs = [e["loc"] for e in r.json()["detail"]["errors"]]
    assert any(loc[-3:] == ["scene", "mesh", "up"] for loc in locs), locs


def test_an_infinite_number_in_the_json_is_a_422_not_a_crash(client):
    """JSON's 1e999 reads as infinity; an offset or count of it is a 422 naming the file's
    problem (it was an OverflowError, a 500, before)."""

    def edit(d):
        d["bufferViews"][0]["byteOffset"] = float("inf")
        return d

    text = glb_with("torus-plain.glb", edit)
    assert b"Infinity" in text
    r = client.post("/api/meshes?filename=inf.glb", content=text, headers=OCTET)
    assert r.status_code == 422, r.text
    assert r.json()["detail"]["message"] == (
        "not a valid GLB file: a field has the wrong type or shape"
    )
