"""The suffix is the format: ``toonlab render -o`` writes PNG, JPEG, WebP,
TIFF, OpenEXR and 16-bit PNG by the file's suffix, each read back with an independent reader
(Pillow, OpenEXR's own, pypng) and compared with the PNG of the same render; any other suffix,
and options that do not fit the suffix, exit 2 naming what works, before anything renders."""

from __future__ import annotations

import io

import numpy as np
import OpenEXR
import png as pypng
import pytest
from PIL import Image

from server.cli import main

from .conftest import PRESETS

TEAPOT = PRESETS / "cel-two-tone-teapot.json"
HDR = PRESETS / "post-hdr-reinhard-teapot.json"
SIZE = "48x40"


def render(tmp_path, capsys, name: str, *args: str, preset=TEAPOT) -> tuple[int, str]:
    code = main(["render", str(preset), "--size", SIZE, "-o", str(tmp_path / name), *args])
    return code, capsys.readouterr().err


def rgb(path) -> tuple[str, np.ndarray]:
    with Image.open(path) as im:
        return im.format, np.asarray(im.convert("RGB")).astype(int)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The 8-bit PNG of the teapot, as ``-o x.png`` writes it."""
    folder = tmp_path_factory.mktemp("ref")
    assert main(["render", str(TEAPOT), "--size", SIZE, "-o", str(folder / "ref.png")]) == 0
    fmt, pixels = rgb(folder / "ref.png")
    assert fmt == "PNG" and pixels.shape == (40, 48, 3)
    return pixels


@pytest.mark.parametrize(
    ("name", "args", "fmt", "max_diff"),
    [
        ("a.tif", (), "TIFF", 0),
        ("a.tiff", (), "TIFF", 0),
        ("a.webp", (), "WEBP", 0),  # lossless unless --quality
        ("q.webp", ("--quality", "80"), "WEBP", None),
        ("a.jpg", (), "JPEG", None),
        ("a.JPEG", ("--quality", "95"), "JPEG", None),
    ],
)
def test_each_8bit_suffix_writes_its_format(tmp_path, capsys, reference, name, args, fmt, max_diff):
    code, err = render(tmp_path, capsys, name, *args)
    assert code == 0, err
    got_fmt, pixels = rgb(tmp_path / name)
    assert got_fmt == fmt
    diff = np.abs(pixels - reference)
    if max_diff is not None:
        assert diff.max() == max_diff
    else:  # lossy: close on average, and not the same bytes as the lossless file
        assert diff.mean() < 4.0 and diff.max() > 0


def test_jpeg_quality_changes_the_file(tmp_path, capsys):
    sizes = {}
    for q in ("20", "95"):
        assert render(tmp_path, capsys, f"q{q}.jpg", "--quality", q)[0] == 0
        sizes[q] = (tmp_path / f"q{q}.jpg").stat().st_size
    assert sizes["20"] < sizes["95"]


def test_exr_writes_the_hdr_target_unclamped(tmp_path, capsys):
    code, err = render(tmp_path, capsys, "c.exr", "--target", "color", preset=HDR)
    assert code == 0, err
    exr = OpenEXR.File(str(tmp_path / "c.exr"), separate_channels=True)
    ch = {n: c.pixels for n, c in exr.channels().items()}
    assert sorted(ch) == ["A", "B", "G", "R"] and ch["R"].dtype == np.float16
    assert ch["R"].shape == (40, 48)
    assert float(ch["R"].max()) > 1.0  # an 8-bit PNG of the same target clamps this
    assert exr.header()["toonlab:target"] == "color"
    assert render(tmp_path, capsys, "c.png", "--target", "color", preset=HDR)[0] == 0
    _, png = rgb(tmp_path / "c.png")
    clamped = np.clip(
        np.round(np.stack([ch[c] for c in "RGB"], -1).astype(np.float32) * 255), 0, 255
    )
    assert np.abs(clamped - png).max() <= 1


def test_png_depth_16_writes_the_normal_at_16_bits(tmp_path, capsys):
    code, err = render(tmp_path, capsys, "n.png", "--target", "normal", "--depth", "16")
    assert code == 0, err
    w, h, rows, info = pypng.Reader(filename=str(tmp_path / "n.png")).read()
    assert (w, h, info["bitdepth"], info["planes"]) == (48, 40, 16, 3)
    n16 = np.vstack([np.asarray(r, np.uint16) for r in rows]).reshape(40, 48, 3)
    assert render(tmp_path, capsys, "n8.png", "--target", "normal")[0] == 0
    _, n8 = rgb(tmp_path / "n8.png")
    assert np.abs(np.round(n16 / 257.0) - n8).max() <= 1
    assert n16[0, 0].tolist() == [32768, 32768, 65535]  # the background normal (0, 0, 1)
    code, err = render(tmp_path, capsys, "d.png", "--target", "depth", "--depth", "16")
    assert code == 0, err
    with Image.open(tmp_path / "d.png") as im:
        assert im.mode == "I;16" and im.size == (48, 40)


@pytest.mark.parametrize(
    ("name", "args", "words"),
    [
        ("x.bmp", (), ["x.bmp", ".png, .jpg, .jpeg, .webp, .tif, .tiff, .exr, .svg, .pdf"]),
        ("x.txt", (), ["the suffix is the format"]),
        ("noext", (), ["the suffix is the format"]),
        ("x.png", ("--quality", "80"), ["--quality is for .jpg, .jpeg and .webp"]),
        ("x.tif", ("--quality", "80"), ["--quality is for"]),
        ("x.jpg", ("--quality", "0"), ["--quality must be within 1..100"]),
        ("x.webp", ("--quality", "101"), ["--quality must be within 1..100"]),
        ("x.jpg", ("--depth", "16"), ["--depth 16 is for a .png"]),
        ("x.png", ("--depth", "16"), ["--depth 16 is for --target normal or depth"]),
        ("x.svg", ("--quality", "80"), ["not a vector drawing"]),
        ("x.exr", ("--frames", "2"), ["use .webp, .gif, .apng"]),
    ],
)
def test_refused_suffixes_and_options_exit_2_naming_what_works(tmp_path, capsys, name, args, words):
    code, err = render(tmp_path, capsys, name, *args)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "done," not in err  # one line; nothing rendered
    assert all(w in lines[0] for w in words), lines[0]
    assert not (tmp_path / name).exists()


RIPPLE = PRESETS / "post-ripple-artefact.json"  # animated by u_time


def test_a_numbered_sequence_writes_its_suffixs_format(tmp_path, capsys):
    """Frames into a folder in the still format the pattern's suffix names: TIFF holds the
    same pixels as the folder of PNGs; JPEG takes --quality."""
    common = ["render", str(RIPPLE), "--size", "40x40", "--frames", "3", "--fps", "8"]
    assert main([*common, "-o", f"{tmp_path}/pngs/"]) == 0
    assert main([*common, "-o", f"{tmp_path}/tifs/r-%03d.tif"]) == 0
    assert main([*common, "-o", f"{tmp_path}/jpgs/r-%d.jpg", "--quality", "85"]) == 0
    capsys.readouterr()
    pngs = sorted((tmp_path / "pngs").iterdir())
    assert [p.name for p in pngs] == ["frame-0000.png", "frame-0001.png", "frame-0002.png"]
    tifs = sorted((tmp_path / "tifs").iterdir())
    assert [p.name for p in tifs] == ["r-000.tif", "r-001.tif", "r-002.tif"]
    jpgs = sorted((tmp_path / "jpgs").iterdir())
    assert [p.name for p in jpgs] == ["r-0.jpg", "r-1.jpg", "r-2.jpg"]
    for png, tif, jpg in zip(pngs, tifs, jpgs, strict=True):
        _, want = rgb(png)
        fmt, got = rgb(tif)
        assert fmt == "TIFF" and np.array_equal(got, want)
        fmt, lossy = rgb(jpg)
        assert fmt == "JPEG" and np.abs(lossy - want).mean() < 12.0
        # At the asked quality: Pillow's own JPEG of the PNG frame at 85 is the same file.
        buf = io.BytesIO()
        Image.fromarray(want.astype(np.uint8)).save(buf, format="JPEG", quality=85)
        assert jpg.read_bytes() == buf.getvalue()
    assert not np.array_equal(rgb(tifs[0])[1], rgb(tifs[1])[1])  # the ripple moves


@pytest.mark.parametrize(
    ("output", "args", "words"),
    [
        ("seq/r-%04d.exr", (), ["numbered sequence", ".png, .jpg, .jpeg, .webp, .tif, .tiff"]),
        ("seq/r-%04d.gif", (), ["numbered sequence"]),  # GIF is an animation's, not a frame's
        ("anim.webp", ("--quality", "80"), ["--quality is for .jpg, .jpeg and .webp"]),
        ("seq/r-%04d.tif", ("--quality", "80"), ["--quality is for", "numbered sequence"]),
        ("seq/r-%04d.png", ("--depth", "16"), ["--depth is for one image"]),
    ],
)
def test_refused_frame_outputs_exit_2(tmp_path, capsys, output, args, words):
    out = f"{tmp_path}/{output}"
    code = main(["render", str(RIPPLE), "--size", "32x32", "--frames", "2", "-o", out, *args])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "done," not in err
    assert all(w in err for w in words), err
    assert not (tmp_path / "seq").exists() and not (tmp_path / "anim.webp").exists()
