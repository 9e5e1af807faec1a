"""Files that are not meshes: a clear "not a valid FMT file" 422, never the
parser's internals ("No module named 'charset_normalizer'" was the message for a binary .obj)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from server.render.meshes.loader import MeshError, parse_mesh_bytes
from tests.helpers import TOKEN

FORMATS = ("obj", "ply", "stl", "glb")
OCTET = {"content-type": "application/octet-stream", **TOKEN}


def noise(seed: int, size: int = 4096) -> bytes:
    return np.random.default_rng(seed).integers(0, 256, size, dtype=np.uint8).tobytes()


@pytest.mark.parametrize("fmt", FORMATS)
def test_random_bytes_are_not_a_valid_file(fmt):
    for seed in range(3):
        with pytest.raises(MeshError) as err:
            parse_mesh_bytes(noise(seed), fmt, "x", 1000)
        assert str(err.value).startswith(f"not a valid {fmt.upper()} file: "), str(err.value)


def test_undecodable_obj_text_without_the_encoding_detector(monkeypatch):
    """Latin-1 high bytes, no NUL: trimesh asks charset_normalizer for the encoding; whether or
    not it is installed, the answer names the format, not the missing module."""
    data = bytes(range(0x80, 0x100)) * 16
    monkeypatch.setitem(sys.modules, "charset_normalizer", None)  # import fails
    with pytest.raises(MeshError) as err:
        parse_mesh_bytes(data, "obj", "x", 1000)
    assert str(err.value) == "not a valid OBJ file: it is not text in a known encoding"
    assert "module" not in str(err.value)


@pytest.mark.parametrize("fmt", FORMATS)
def test_random_bytes_upload_is_a_422_naming_the_format(client, fmt):
    r = client.post(f"/api/meshes?filename=noise.{fmt}", content=noise(7), headers=OCTET)
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert detail["error"] == "mesh"
    assert detail["message"].startswith(f"not a valid {fmt.upper()} file: ")
    assert "module" not in detail["message"]
    listed = client.get("/api/meshes").json()["uploads"]
    assert not any(name.endswith(f".{fmt}") for name in listed)  # nothing kept
