"""Parameters of the X-toon, TF2 and Gooch techniques: bad input is a 422 that names the field
(through the API and its real worker), user images are checked where they are read, and a
parameter that is only a uniform rebuilds nothing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from server.render.image_refs import ImageError
from server.render.images import load_user_image

from .helpers import ortho_sphere

LOC = ["body", "material", "params"]


def body(technique: str, params: dict) -> dict:
    return ortho_sphere(params, size=32, technique=technique).model_dump(mode="json")


def post_raw(client, technique: str, params: dict):
    """Post a preset whose params are not validated here (they are meant to be wrong)."""
    preset = body(technique, {})
    preset["material"]["params"] = params
    return client.post("/api/render", json=preset)


def locs(response) -> list[list]:
    return [e["loc"] for e in response.json()["detail"]["errors"]]


# -- validation: bounds, names, cross-field checks ---------------------------------------------

BAD_VALUES = [
    ("xtoon", {"detail_exponent": -1}, ["detail_exponent"]),
    ("xtoon", {"z_min": 0}, ["z_min"]),
    ("xtoon", {"z_min": 4.0, "z_max": 3.0}, ["z_max"]),
    ("xtoon", {"filter": "cubic"}, ["filter"]),
    ("tf2", {"alpha": 9}, ["alpha"]),
    ("tf2", {"gamma": 0}, ["gamma"]),
    ("tf2", {"k_spec": 0.5}, ["k_spec"]),
    ("tf2", {"k_rim": 0}, ["k_rim"]),
    ("tf2", {"up": [0, 0, 0]}, ["up"]),
    ("tf2", {"ambient": {"pos_y": "sky blue"}}, ["ambient", "pos_y"]),
    ("tf2", {"warp_stops": [{"position": 0.0, "color": "#000000"}]}, ["warp_stops"]),
    ("tf2", {"debug": "everything"}, ["debug"]),
    ("gooch", {"b": 1.5}, ["b"]),
    ("gooch", {"highlight_exponent": 0}, ["highlight_exponent"]),
    ("gooch", {"texture_size": 1}, ["texture_size"]),
    (
        "gooch",
        {"stops": [{"position": 0.8, "color": "#000000"}, {"position": 0.2, "color": "#ffffff"}]},
        ["stops"],
    ),
    ("gooch", {"stops": [{"position": 1.5, "color": "#000000"}] * 2}, ["stops", 0, "position"]),
    ("gooch", {"unknown_knob": 1}, ["unknown_knob"]),
]


@pytest.mark.parametrize(("technique", "params", "field"), BAD_VALUES)
def test_out_of_range_parameters_name_the_field(client, technique, params, field):
    r = post_raw(client, technique, params)
    assert r.status_code == 422, r.text
    assert LOC + field in locs(r)


@pytest.mark.parametrize(
    ("technique", "params", "field", "known"),
    [
        ("xtoon", {"tone_map": "sunset"}, "tone_map", "rim_light"),
        ("xtoon", {"detail": "curvature"}, "detail", "orientation"),
        ("tf2", {"warp_ramp": "tf3"}, "warp_ramp", "tf2_warm"),
        ("gooch", {"gradient": "rainbow"}, "gradient", "formula"),
    ],
)
def test_unknown_names_list_the_known_ones(client, technique, params, field, known):
    r = post_raw(client, technique, params)
    assert r.status_code == 422
    [error] = [e for e in r.json()["detail"]["errors"] if e["loc"] == [*LOC, field]]
    assert known in error["msg"]


@pytest.mark.parametrize(
    "image",
    ["../secret.png", "file:../x.png", "file:sub/x.png", "file:x.jpg", "upload:XYZ.png", "/x.png"],
)
def test_image_names_are_checked_at_validation(client, image):
    r = post_raw(client, "xtoon", {"tone_map": "image", "image": image})
    assert r.status_code == 422
    assert [*LOC, "image"] in locs(r)


def test_image_tone_map_needs_an_image(client):
    r = post_raw(client, "xtoon", {"tone_map": "image"})
    assert r.status_code == 422
    assert [*LOC, "image"] in locs(r)


# -- user images, checked in the worker ---------------------------------------------------------


def save(folder: Path, name: str, array: np.ndarray, fmt: str = "PNG") -> None:
    folder.mkdir(parents=True, exist_ok=True)
    Image.fromarray(array).save(folder / name, format=fmt)


def gradient(h: int, w: int) -> np.ndarray:
    return np.linspace(0, 255, h * w * 3).reshape(h, w, 3).astype(np.uint8)


def image_reply(client, name: str):
    return client.post("/api/render", json=body("xtoon", {"tone_map": "image", "image": name}))


def test_a_good_user_tone_map_renders(client, app_settings):
    save(app_settings.textures_dir, "good.png", gradient(16, 32))
    assert image_reply(client, "file:good.png").status_code == 200


@pytest.mark.parametrize(
    ("name", "make", "words"),
    [
        ("missing.png", None, "not found"),
        ("wide.png", lambda d, n: save(d, n, gradient(4, 1025)), "1025×4"),
        ("thin.png", lambda d, n: save(d, n, gradient(8, 1)), "1×8"),
        ("photo.png", lambda d, n: save(d, n, gradient(8, 8), "JPEG"), "not a readable PNG"),
        ("text.png", lambda d, n: (d / n).write_text("hello"), "not a readable PNG"),
    ],
)
def test_bad_user_images_are_422_naming_the_field(client, app_settings, name, make, words):
    if make is not None:
        make(app_settings.textures_dir, name)
    r = image_reply(client, f"file:{name}")
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert detail["error"] == "image"
    [error] = detail["errors"]
    assert error["loc"] == [*LOC, "image"]
    assert words in error["msg"]


def test_missing_upload_is_422(client):
    r = image_reply(client, "upload:" + "ab" * 16 + ".png")
    assert r.status_code == 422
    assert locs(r) == [[*LOC, "image"]]


@pytest.mark.parametrize("mode", ["P", "L", "LA", "RGBA", "I;16"])
def test_user_images_are_converted_to_rgb(tmp_path, mode):
    rgb = gradient(6, 10)
    if mode == "I;16":
        grey = np.ascontiguousarray(rgb[..., 0].astype("<u2") * 257)
        img = Image.frombytes("I;16", (10, 6), grey.tobytes())
        want = np.repeat(rgb[..., :1], 3, axis=2)
    else:
        img = Image.fromarray(rgb).convert(mode)
        want = np.asarray(img.convert("RGB"))
    img.save(tmp_path / "m.png")
    got = load_user_image("file:m.png", {"file": tmp_path})
    assert got.shape == (6, 10, 3) and got.dtype == np.uint8
    assert np.abs(got.astype(int) - want.astype(int)).max() <= 1


def test_image_size_limits(tmp_path):
    save(tmp_path, "big.png", np.zeros((2, 1024, 3), np.uint8))
    assert load_user_image("file:big.png", {"file": tmp_path}).shape == (2, 1024, 3)
    with pytest.raises(ImageError, match="within 2..64") as info:
        load_user_image("file:big.png", {"file": tmp_path}, max_size=64, loc=("p", "image"))
    assert info.value.loc == ("p", "image")


def test_no_folder_configured(tmp_path):
    with pytest.raises(ImageError, match="no folder"):
        load_user_image("file:x.png", {"file": None})


# -- what a parameter change rebuilds -----------------------------------------------------------

NOTHING = {
    "programs_compiled": 0,
    "meshes_uploaded": 0,
    "textures_uploaded": 0,
    "framebuffers_created": 0,
}


@pytest.mark.parametrize(
    ("technique", "first", "uniform_only", "texture_content"),
    [
        ("xtoon", {}, {"detail_exponent": 3.0, "detail": "depth"}, {"tone_map": "aerial"}),
        ("tf2", {}, {"alpha": 0.7, "k_rim": 5.0, "debug": "rim"}, {"warp_ramp": "two_band"}),
        ("gooch", {}, {"highlight": True, "lighting": "per_fragment"}, {"b": 0.7}),
    ],
)
def test_uniform_parameters_upload_nothing(
    renderer, technique, first, uniform_only, texture_content
):
    renderer.render(ortho_sphere(first, size=32, technique=technique))
    again = renderer.render(ortho_sphere(uniform_only, size=32, technique=technique))
    assert again.built == NOTHING
    moved = renderer.render(ortho_sphere(texture_content, size=32, technique=technique))
    assert moved.built == {**NOTHING, "textures_uploaded": 1}
