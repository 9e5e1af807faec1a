"""Clean messages: no markup in --help, no pydantic prefixes ("Value error, ")
in the API's or the command line's messages, and a write the disk has no room for answered
with what failed and why: 507 Insufficient Storage in the one error shape, or the command's
non-zero exit with the same words; nothing half-written is left behind.

The full disk is a write that raises ENOSPC where a full filesystem raises it (the fsync that
makes a file durable, on a file with data in it): server/atomic.py's own cleanup then runs as
it would on a real full disk."""

from __future__ import annotations

import errno
import io
import os
from pathlib import Path

import pytest
from PIL import Image

import server.atomic
from server.cli import build_parser, main

from .conftest import PRESETS
from .test_cli import toonlab

TOKEN = {"X-Toonlab-Token": "test-token"}
OCTET = {"content-type": "application/octet-stream", **TOKEN}
TEAPOT = PRESETS / "cel-two-tone-teapot.json"
NO_SPACE = os.strerror(errno.ENOSPC)  # "No space left on device"
TRIANGLE_OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def refuse_writes(monkeypatch, code: int = errno.ENOSPC) -> None:
    """Every file with data in it fails to reach the disk with ``code``; empty files (the
    command line's check that a folder takes files) still can, as on a nearly full disk."""
    real = os.fsync

    def fsync(fd: int) -> None:
        if os.path.isfile(f"/proc/self/fd/{fd}") and os.fstat(fd).st_size > 0:
            raise OSError(code, os.strerror(code))
        real(fd)

    monkeypatch.setattr(server.atomic.os, "fsync", fsync)


def everything_in(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()} if folder.exists() else set()


# -- --help ----------------------------------------------------------------------------------


def test_help_has_no_markup():
    parser = build_parser()
    subparsers = next(a for a in parser._actions if a.dest == "command").choices
    for name, helped in [("toonlab", parser), *subparsers.items()]:
        text = helped.format_help()
        assert "`" not in text, (name, text)
        assert ":func:" not in text and ":class:" not in text, name
    assert parser.format_help().splitlines()[2].startswith("The toonlab command")


# -- no library prefixes -------------------------------------------------------------------------


def test_api_messages_have_no_pydantic_prefix(client):
    r = client.post("/api/render", json={"size": [8, 8]})
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert detail["message"] == "body.size: width and height must be within 16..4096"
    assert detail["errors"][0]["msg"] == "width and height must be within 16..4096"
    # A message that carries a nested model's message: neither keeps the prefix.
    stencil = {
        "size": [32, 32],
        "post": [
            {
                "technique": "stencil",
                "params": {
                    "areas": [{"shape": "rect", "effect": "blur", "params": {"radius": -4}}]
                },
            }
        ],
    }
    r = client.post("/api/render", json=stencil)
    assert r.status_code == 422
    text = r.text
    assert "Value error" not in text and "Assertion failed" not in text
    assert "params.radius: Input should be greater than or equal to 1" in text


def test_cli_messages_have_no_pydantic_prefix(tmp_path, capsys):
    code = main(["render", str(TEAPOT), "--size", "8x8", "-o", str(tmp_path / "x.png")])
    err = capsys.readouterr().err
    assert code == 2
    assert "Value error" not in err
    assert "size: width and height must be within 16..4096" in err


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("0", "Input should be greater than 0"),
        ("soon", "Input should be a valid number, unable to parse string as a number"),
    ],
)
def test_a_bad_setting_is_one_line_naming_its_variable(value, words):
    import subprocess
    import sys

    from server.config import REPO_ROOT

    env = {**os.environ, "TOONLAB_BATCH_DEADLINE_S": value}
    done = subprocess.run(
        [sys.executable, "-m", "server.cli", "regress", "--preset", "cel-two-tone-teapot"],
        env=env, cwd=REPO_ROOT, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.splitlines() == [f"toonlab: TOONLAB_BATCH_DEADLINE_S: {words}"]


def test_a_broken_preset_file_is_listed_without_the_prefix(client):
    presets = client.app.state.settings.presets_dir
    (presets / "tiny-broken.json").write_text('{"name": "tiny-broken", "size": [8, 8]}')
    try:
        broken = client.get("/api/presets").json()["broken"]
    finally:
        (presets / "tiny-broken.json").unlink()
    assert broken["tiny-broken"] == "size: width and height must be within 16..4096"


# -- a full disk -------------------------------------------------------------------------------


def _tiny_png() -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", (8, 4), (10, 200, 30)).save(buf, format="PNG")
    return buf.getvalue()


@pytest.mark.parametrize(
    ("url", "data", "filename"),
    [
        ("/api/meshes?filename=tri-full.obj", TRIANGLE_OBJ + b"# full\n", "tri-full.obj"),
        ("/api/images?filename=ramp-full.png", _tiny_png(), "ramp-full.png"),
    ],
    ids=["mesh", "image"],
)
def test_an_upload_on_a_full_disk_is_a_507_leaving_nothing(
    client, monkeypatch, url, data, filename
):
    uploads = client.app.state.settings.uploads_dir
    before = everything_in(uploads)
    refuse_writes(monkeypatch)
    r = client.post(url, content=data, headers=OCTET)
    assert r.status_code == 507, r.text
    assert r.json() == {
        "detail": {
            "error": "insufficient_storage",
            "message": f"the upload {filename} cannot be written: {NO_SPACE}",
        }
    }
    assert everything_in(uploads) == before  # no file, no temp file
    monkeypatch.undo()
    assert client.post(url, content=data, headers=OCTET).status_code == 201


def test_an_upload_the_os_refuses_otherwise_is_a_409(client, monkeypatch):
    refuse_writes(monkeypatch, errno.EACCES)
    r = client.post("/api/meshes?filename=tri-denied.obj", content=TRIANGLE_OBJ, headers=OCTET)
    assert r.status_code == 409, r.text
    assert r.json()["detail"]["error"] == "unusable_file"
    assert r.json()["detail"]["message"].endswith(f"cannot be written: {os.strerror(errno.EACCES)}")


def test_a_preset_save_on_a_full_disk_is_a_507_leaving_nothing(client, monkeypatch):
    presets = client.app.state.settings.presets_dir
    before = everything_in(presets)
    refuse_writes(monkeypatch)
    body = {"size": [32, 32]}
    r = client.put("/api/presets/newone", json=body, headers=TOKEN)
    assert r.status_code == 507, r.text
    assert r.json()["detail"] == {
        "error": "insufficient_storage",
        "message": f"preset file newone.json cannot be written: {NO_SPACE}",
    }
    assert everything_in(presets) == before
    # An existing preset stays as it was.
    old = (presets / "cel-two-tone-teapot.json").read_bytes()
    r = client.put("/api/presets/cel-two-tone-teapot", json=body, headers=TOKEN)
    assert r.status_code == 507
    assert (presets / "cel-two-tone-teapot.json").read_bytes() == old
    assert everything_in(presets) == before


def test_the_openapi_names_507_where_a_file_is_written(client):
    doc = client.get("/openapi.json").json()
    for method, path in (
        ("put", "/api/presets/{name}"),
        ("post", "/api/meshes"),
        ("post", "/api/images"),
    ):
        assert "507" in doc["paths"][path][method]["responses"], (method, path)


@pytest.mark.parametrize("name", ["x.png", "x.exr"])
def test_the_cli_on_a_full_disk_exits_1_with_the_same_words(tmp_path, monkeypatch, capsys, name):
    out = tmp_path / "out" / name
    out.parent.mkdir()
    refuse_writes(monkeypatch)
    code = main(["render", str(TEAPOT), "--size", "32x32", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 1, err
    assert err.strip() == f"toonlab: cannot write {out}: {NO_SPACE}"
    assert everything_in(out.parent) == set()


def test_a_command_whose_report_meets_a_full_device_says_so_without_a_traceback():
    # Every write to /dev/full is ENOSPC: a full disk without filling one.
    for args in (
        ["gl", "--json", "/dev/full"],
        ["regress", "--preset", "cel-two-tone-teapot", "--junit", "/dev/full"],
        ["regress", "--preset", "cel-two-tone-teapot", "--json", "/dev/full"],
    ):
        done = toonlab(*args)
        assert done.returncode == 1, done.stderr
        assert done.stderr.splitlines()[-1] == f"toonlab: cannot write /dev/full: {NO_SPACE}"
        assert "Traceback" not in done.stderr
