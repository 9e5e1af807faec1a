"""The PNG encoders: every path of encode_frame gives Pillow's pixels back, and the
fast path writes a PNG whose chunks, header and rows check out against an independent reading
(zlib and the PNG spec here, not Pillow)."""

from __future__ import annotations

import json
import struct
import zlib

import numpy as np
import pytest
from PIL import Image

from server.preset import Preset
from server.render import png
from server.render.png import decode_png, encode_frame, encode_png
from server.worker.protocol import render_job

from .conftest import GOLDEN, PRESETS

RNG = np.random.default_rng(25)


def pillow_pixels(data: bytes) -> np.ndarray:
    """What Pillow decodes, in the encoded image's own mode (not converted to RGB)."""
    import io

    with Image.open(io.BytesIO(data)) as img:
        return np.asarray(img)


def chunks(data: bytes) -> list[tuple[bytes, bytes]]:
    """The file's chunks, each CRC checked (PNG spec, section 5.3)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    out, at = [], 8
    while at < len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        kind, body = data[at + 4 : at + 8], data[at + 8 : at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length : at + 12 + length])
        assert crc == zlib.crc32(kind + body), kind
        out.append((kind, body))
        at += 12 + length
    return out


def independent_rows(data: bytes) -> tuple[tuple[int, ...], np.ndarray]:
    """IHDR's fields and the unfiltered rows, read with zlib alone (the fast path writes filter
    type 0, None, on every row)."""
    found = chunks(data)
    assert [k for k, _ in found] == [b"IHDR", b"IDAT", b"IEND"]
    header = struct.unpack(">IIBBBBB", found[0][1])
    width, height, depth, colour = header[:4]
    channels = {0: 1, 2: 3, 6: 4}[colour]
    raw = np.frombuffer(zlib.decompress(found[1][1]), np.uint8).reshape(height, -1)
    assert depth == 8 and raw.shape[1] == 1 + width * channels
    assert not raw[:, 0].any()
    return header, raw[:, 1:].reshape(height, width, channels)


def golden_frames() -> list[str]:
    return sorted(p.stem for p in GOLDEN.glob("*.png"))


def test_the_fast_encoder_is_installed():
    """isal is a declared dependency: a test run without it would only see Pillow's path."""
    assert png.fast_encoder() == "isal"


@pytest.mark.parametrize("name", golden_frames())
def test_presets_frames_decode_to_pillows_pixels(name):
    pixels = decode_png((GOLDEN / f"{name}.png").read_bytes())
    data = encode_frame(pixels)
    assert np.array_equal(pillow_pixels(data), pixels)
    assert np.array_equal(pillow_pixels(data), pillow_pixels(encode_png(pixels)))
    header, rows = independent_rows(data)
    assert header == (pixels.shape[1], pixels.shape[0], 8, 2, 0, 0, 0)
    assert np.array_equal(rows, pixels)


@pytest.mark.parametrize(
    "pixels",
    [
        RNG.integers(0, 256, (1, 1, 3), np.uint8),
        RNG.integers(0, 256, (7, 3, 3), np.uint8),  # odd sides, rows of 9 bytes
        RNG.integers(0, 256, (257, 129, 3), np.uint8),  # noise: deflate's worst case
        RNG.integers(0, 256, (33, 65, 4), np.uint8),  # RGBA, every alpha
        RNG.integers(0, 256, (40, 23), np.uint8),  # greyscale
        np.zeros((600, 1000, 3), np.uint8),  # wider than tall, one colour
    ],
    ids=["1x1", "odd", "noise", "rgba", "grey", "flat"],
)
@pytest.mark.parametrize("level", [0, 1])
def test_fast_path_shapes(pixels, level):
    data = encode_frame(pixels, level)
    _, rows = independent_rows(data)
    assert np.array_equal(rows.reshape(pixels.shape), pixels)
    assert np.array_equal(pillow_pixels(data), pillow_pixels(encode_png(pixels)))


def test_a_view_is_encoded_as_its_pixels():
    """Frames are contiguous, but a flipped or strided view must not be written as its base."""
    base = RNG.integers(0, 256, (64, 96, 3), np.uint8)
    for view in (base[::-1], base[:, ::2], base[8:40, 16:80]):
        assert np.array_equal(pillow_pixels(encode_frame(view)), view)


@pytest.mark.parametrize(
    ("pixels", "level"),
    [
        (RNG.integers(0, 256, (16, 24, 3), np.uint8), 6),  # a level above 1: Pillow's
        (RNG.integers(0, 1 << 16, (16, 24), np.uint16), 1),  # 16-bit
        (RNG.integers(0, 256, (16, 24, 2), np.uint8), 1),  # grey + alpha
    ],
    ids=["level-6", "16-bit", "grey-alpha"],
)
def test_what_the_fast_path_does_not_take_is_pillows(pixels, level):
    data = encode_frame(pixels, level)
    assert data == encode_png(pixels, level)
    assert np.array_equal(pillow_pixels(data), pixels)


def test_without_isal_pillow_encodes(monkeypatch):
    pixels = decode_png((GOLDEN / "cel-two-tone-teapot.png").read_bytes())
    monkeypatch.setattr(png, "_isal", None)
    assert png.fast_encoder() == "pillow"
    for level in (0, 1):
        data = encode_frame(pixels, level)
        assert data == encode_png(pixels, level)
        assert np.array_equal(pillow_pixels(data), pixels)


def test_the_worker_sends_the_fast_encoding(worker_pool):
    """What REST and the stream answer: the worker's PNG is encode_frame's, the pixels the
    default preset's golden within the regression's tolerance (the golden is llvmpipe's)."""
    preset = Preset.model_validate(json.loads((PRESETS / "cel-two-tone-teapot.json").read_text()))
    reply = worker_pool.call(render_job(preset.model_dump(mode="json")), deadline=30.0)
    header, rows = independent_rows(reply["png"])
    assert header[:2] == (preset.width, preset.height)
    assert np.array_equal(rows, pillow_pixels(reply["png"]))
    golden = decode_png((GOLDEN / "cel-two-tone-teapot.png").read_bytes())
    off = (np.abs(rows.astype(int) - golden.astype(int)) > 8).any(axis=2).mean()
    assert off <= 0.005
