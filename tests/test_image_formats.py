"""Images in the formats people use: OpenEXR of a target's stored values and 16-bit
PNG of the G-buffer's views, over REST, each read back with an independent reader (OpenEXR's
own, Pillow, pypng) and compared pixel by pixel with json-probe, the API's own readout."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import OpenEXR
import png as pypng
import pytest
from PIL import Image

from server.render.image_formats import encode_exr, encode_png16

from .conftest import PRESETS

HDR = json.loads((PRESETS / "post-hdr-reinhard-teapot.json").read_text())
TEAPOT = json.loads((PRESETS / "cel-two-tone-teapot.json").read_text())
SIZE = [48, 48]


def read_exr(data: bytes) -> tuple[dict, dict[str, np.ndarray]]:
    exr = OpenEXR.File(io.BytesIO(data), separate_channels=True)
    return exr.header(), {name: ch.pixels for name, ch in exr.channels().items()}


def probe(client, body, target, x, y) -> dict:
    r = client.post(f"/api/render?format=json-probe&x={x}&y={y}&target={target}", json=body)
    assert r.status_code == 200, r.text
    return r.json()


def rgba_of(channels: dict[str, np.ndarray], x: int, y: int) -> list:
    return [channels[c][y, x] for c in "RGBA"]


# -- the encoders alone ------------------------------------------------------------------------


def test_png16_encoder_reads_back_with_pypng_and_pillow():
    rng = np.random.default_rng(29)
    rgb = rng.integers(0, 65536, (5, 7, 3), dtype=np.uint16)
    w, h, rows, info = pypng.Reader(bytes=encode_png16(rgb)).read()
    assert (w, h, info["bitdepth"], info["planes"]) == (7, 5, 16, 3)
    assert np.array_equal(np.vstack([np.asarray(r, np.uint16) for r in rows]).reshape(5, 7, 3), rgb)
    grey = rng.integers(0, 65536, (6, 3), dtype=np.uint16)
    with Image.open(io.BytesIO(encode_png16(grey))) as im:
        assert im.mode == "I;16"
        assert np.array_equal(np.asarray(im), grey)


def test_exr_encoder_keeps_every_value_as_it_is():
    values = np.array(
        [[[1e4, -3.5, 0.25, 1.0], [math.inf, -math.inf, math.nan, 0.0]]], dtype=np.float32
    )
    for dtype in (np.float16, np.float32):
        header, ch = read_exr(encode_exr(values.astype(dtype), {"toonlab:target": "x"}))
        assert header["toonlab:target"] == "x"
        assert {c.dtype for c in ch.values()} == {np.dtype(dtype)}
        got = np.stack([ch[c] for c in "RGBA"], axis=-1)
        assert np.array_equal(got, values.astype(dtype), equal_nan=True)


# -- the worker's job ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("fmt", "target", "words"),
    [("bmp", "final", "unknown image format 'bmp'"), ("png16", "color", "not 'color'")],
)
def test_the_worker_refuses_a_format_it_cannot_write_as_a_user_error(renderer, fmt, target, words):
    from server.worker.process import handle

    job = {"op": "image", "preset": {"size": [16, 16]}, "target": target, "format": fmt}
    reply = handle(renderer, job, None)  # type: ignore[arg-type] - the image job needs none
    assert reply["ok"] is False and reply["kind"] == "format"
    assert words in reply["detail"]


# -- over REST -----------------------------------------------------------------------------------


def test_an_hdr_target_as_exr_equals_json_probe_at_its_pixels(client):
    body = {**HDR, "size": SIZE}
    r = client.post("/api/render?format=exr&target=color", json=body)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "image/x-exr"
    assert r.headers["x-precision"] == "float16"
    header, ch = read_exr(r.content)
    assert sorted(ch) == ["A", "B", "G", "R"]
    assert all(c.dtype == np.float16 and c.shape == (48, 48) for c in ch.values())
    renderer = client.get("/api/gl").json()["renderer"]
    assert header["toonlab:renderer"] == renderer
    assert header["toonlab:target"] == "color"
    assert header["toonlab:precision"] == "float16"
    assert "RGBA" in header["toonlab:channels"].replace(", ", "")
    # HDR: lit pixels past 1, kept as stored (an 8-bit PNG clamps them to 255).
    r_channel = ch["R"].astype(np.float32)
    assert r_channel.max() > 1.0
    y, x = np.unravel_index(int(np.argmax(r_channel)), r_channel.shape)
    for px, py in ((int(x), int(y)), (24, 24), (0, 0)):
        stored = probe(client, body, "color", px, py)
        assert stored["precision"] == "float16"
        assert rgba_of(ch, px, py) == [np.float16(v) for v in stored["rgba"]], (px, py)


def test_non_finite_stored_values_stay_in_the_exr(client):
    # A kernel of 1e308 is +Inf as a float32 uniform: the lit pixels of the rgba32f frame are Inf.
    body = {
        "size": [32, 32],
        "hdr": "rgba32f",
        "post": [{"technique": "convolution", "params": {"kernel": [[1e308]]}}],
    }
    r = client.post("/api/render?format=exr", json=body)
    assert r.status_code == 200, r.text
    assert r.headers["x-precision"] == "float32"
    _, ch = read_exr(r.content)
    assert ch["R"].dtype == np.float32
    stored = probe(client, body, "final", 16, 16)
    want = [math.inf if v == "inf" else -math.inf if v == "-inf" else v for v in stored["rgba"]]
    got = [float(v) for v in rgba_of(ch, 16, 16)]
    assert "inf" in stored["rgba"] or "nan" in stored["rgba"]
    assert np.array_equal(np.float32(got), np.float32(want), equal_nan=True)
    assert not np.isfinite(ch["R"]).all()


def test_an_8bit_target_as_exr_holds_the_png_values_over_255(client):
    body = {**TEAPOT, "size": SIZE}
    exr = client.post("/api/render?format=exr", json=body)
    assert exr.status_code == 200, exr.text
    assert exr.headers["x-precision"] == "8-bit"
    _, ch = read_exr(exr.content)
    png = client.post("/api/render", json=body)
    with Image.open(io.BytesIO(png.content)) as im:
        rgb = np.asarray(im.convert("RGB"))
    assert ch["R"].dtype == np.float32
    got = np.stack([ch[c] for c in "RGB"], axis=-1)
    assert np.array_equal(got, (rgb.astype(np.float32) / np.float32(255.0)))
    assert (ch["A"] == 1.0).all()


def test_png16_of_the_normal_and_the_depth_holds_the_gbuffer_at_16_bits(client):
    body = {**TEAPOT, "size": SIZE}
    normal = client.post("/api/render?format=png16&target=normal", json=body)
    assert normal.status_code == 200, normal.text
    assert normal.headers["content-type"] == "image/png"
    w, h, rows, info = pypng.Reader(bytes=normal.content).read()
    assert (w, h, info["bitdepth"], info["planes"]) == (48, 48, 16, 3)
    n16 = np.vstack([np.asarray(r, np.uint16) for r in rows]).reshape(48, 48, 3)
    depth = client.post("/api/render?format=png16&target=depth", json=body)
    assert depth.status_code == 200, depth.text
    with Image.open(io.BytesIO(depth.content)) as im:
        assert im.mode == "I;16"
        d16 = np.asarray(im)
    for x, y in ((24, 24), (20, 30), (0, 0)):
        stored = probe(client, body, "depth", x, y)
        assert n16[y, x].tolist() == [round(v * 65535) for v in stored["rgba"][:3]], (x, y)
        assert int(d16[y, x]) == round(stored["depth"] * 65535), (x, y)
    # The 8-bit normal view is the same normals at 8 bits.
    png8 = client.post("/api/render?target=normal", json=body)
    with Image.open(io.BytesIO(png8.content)) as im:
        n8 = np.asarray(im.convert("RGB")).astype(int)
    assert np.abs(np.round(n16 / 257.0) - n8).max() <= 1
    # Depth keeps its precision: more levels over the teapot than 8 bits could hold.
    teapot = d16[d16 < 65535]
    assert len(np.unique(teapot)) > 4 * len(np.unique(np.round(teapot / 257.0)))


@pytest.mark.parametrize("target", ["final", "color"])
def test_png16_of_another_target_is_a_422_naming_the_target(client, target):
    r = client.post(f"/api/render?format=png16&target={target}", json={"size": [32, 32]})
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert detail["errors"][0]["loc"] == ["query", "target"]
    assert "normal or depth" in detail["message"]


def test_exr_of_an_unknown_target_is_a_422(client):
    r = client.post("/api/render?format=exr&target=nope", json={"size": [32, 32]})
    assert r.status_code == 422, r.text
    assert "unknown target 'nope'" in r.json()["detail"]["message"]


@pytest.mark.parametrize(
    ("query", "name", "words"),
    [
        ("format=exr&hidden=true", "hidden", "hidden is for format=svg or pdf, not exr"),
        ("format=png16&target=depth&underlay=true", "underlay", "underlay is for format=svg"),
        ("underlay=true", "underlay", "underlay is for format=svg or pdf, not png"),
        ("format=exr&x=3", "x", "x is for format=json-probe, not exr"),
        ("format=svg&y=3", "y", "y is for format=json-probe, not svg"),
    ],
)
def test_a_parameter_the_format_does_not_take_is_a_422_naming_it(client, query, name, words):
    r = client.post(f"/api/render?{query}", json={"size": [32, 32]})
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert detail["errors"][0]["loc"] == ["query", name]
    assert words in detail["message"]
