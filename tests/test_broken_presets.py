"""Preset files that cannot be presets (not UTF-8, Latin-1, a folder named NAME.json) are a 409
on GET and listed as broken, like an empty or truncated one, and no answer names a server path."""

from __future__ import annotations

import shutil

import pytest

BROKEN = {
    "bad-byte": b'\xff{"name": "bad-byte"}',
    "latin": '{"name": "latin", "description": "caf\xe9"}'.encode("latin-1"),
    "empty": b"",
    "truncated": b'{"name": "truncated", "size": [6',
}


@pytest.fixture(scope="module")
def broken_folder(client):
    folder = client.app.state.settings.presets_dir
    for name, data in BROKEN.items():
        (folder / f"{name}.json").write_bytes(data)
    (folder / "x.json").mkdir()
    yield folder
    for name in BROKEN:
        (folder / f"{name}.json").unlink()
    shutil.rmtree(folder / "x.json")


@pytest.mark.parametrize("name", [*BROKEN, "x"])
def test_get_broken_file_is_a_409(client, broken_folder, name):
    r = client.get(f"/api/presets/{name}")
    assert r.status_code == 409, r.text
    detail = r.json()["detail"]
    assert detail["error"] == "broken_file" and name in detail["message"]
    assert detail["errors"] and all("msg" in e for e in detail["errors"])
    assert str(broken_folder) not in r.text and str(broken_folder.parent) not in r.text
    png = client.get(f"/api/presets/{name}.png")
    assert png.status_code == 409 and str(broken_folder.parent) not in png.text


def test_listing_names_each_broken_file_and_still_lists_the_good(client, broken_folder):
    r = client.get("/api/presets")
    assert r.status_code == 200
    listing = r.json()
    assert set(listing["broken"]) == {*BROKEN, "x"}
    assert "cel-two-tone-teapot" in [p["name"] for p in listing["presets"]]
    assert "not UTF-8" in listing["broken"]["bad-byte"]
    assert "0xff" in listing["broken"]["bad-byte"] and "0xe9" in listing["broken"]["latin"]
    assert "folder" in listing["broken"]["x"]
    assert str(broken_folder.parent) not in r.text
