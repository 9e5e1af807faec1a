"""Bad post input through the API and its real worker: a 422 naming the field."""

from __future__ import annotations

import pytest

from .helpers import preset

POST = ["body", "post", 0]


def render(client, post: list[dict]):
    body = preset(size=[32, 32]).model_dump(mode="json")
    body["post"] = post
    return client.post("/api/render", json=body)


def locs(response) -> list[list]:
    detail = response.json()["detail"]
    errors = detail if isinstance(detail, list) else detail["errors"]
    return [e["loc"] for e in errors]


BAD = [
    ("blur", {"radius": 0}, ["radius"]),
    ("blur", {"radius": 17}, ["radius"]),
    ("blur", {"radius": 2.5}, ["radius"]),
    ("blur", {"neighbours": "texture_offset", "radius": 8}, ["radius"]),
    ("blur", {"sigma": 0}, ["sigma"]),
    ("blur", {"kernel": "triangle"}, ["kernel"]),
    ("blur", {"addressing": "wrap"}, ["addressing"]),
    ("contrast", {"contrast": -1}, ["contrast"]),
    ("sepia", {"amount": 2}, ["amount"]),
    ("ripple", {"amplitude": -1}, ["amplitude"]),
    ("ripple", {"wavelength": 0}, ["wavelength"]),
    ("stencil", {"areas": [{"value": 0}]}, ["areas", 0, "value"]),
    ("stencil", {"areas": [{"value": 256}]}, ["areas", 0, "value"]),
    ("stencil", {"areas": [{"rect": [0.5, 0.0, 0.2, 1.0]}]}, ["areas", 0, "rect"]),
    ("stencil", {"areas": [{"effect": "hdr"}]}, ["areas", 0, "effect"]),
    (
        "stencil",
        {"areas": [{"value": 1, "effect": "blur"}, {"value": 1, "effect": "sepia"}]},
        ["areas"],
    ),
    ("stencil", {"blur_radius": 9}, ["blur_radius"]),
]


@pytest.mark.parametrize(("technique", "params", "field"), BAD)
def test_bad_post_parameters_name_the_field(client, technique, params, field):
    r = render(client, [{"technique": technique, "params": params}])
    assert r.status_code == 422, r.text
    assert POST + ["params", *field] in locs(r)


def test_an_unknown_effect_lists_the_known(client):
    r = render(client, [{"technique": "lens_flare"}])  # (bloom was unknown until it existed)
    assert r.status_code == 422
    assert POST in locs(r) or ["body", "post", 0] in [loc[:3] for loc in locs(r)]
    assert "sepia" in r.text and "bloom" in r.text and "lens_flare" in r.text


def test_a_good_chain_renders(client):
    post = [{"technique": "blur", "params": {"radius": 2}}, {"technique": "sepia"}]
    assert render(client, post).status_code == 200
    r = client.post(
        "/api/render", json={"size": [32, 32], "post": post}, params={"target": "blur.horizontal"}
    )
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
