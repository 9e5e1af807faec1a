"""Bad input to depth of field, tone mapping, bloom, convolution and the stencil's ripple, and
to the HDR settings, through the API and its worker: a 422 naming the field."""

from __future__ import annotations

import pytest

from .test_post_errors import POST, locs, render

BAD = [
    ("dof", {"max_radius": 13}, ["max_radius"]),
    ("dof", {"focus_distance": 0}, ["focus_distance"]),
    ("dof", {"aperture": -1}, ["aperture"]),
    ("tone_mapping", {"operator": "filmic"}, ["operator"]),
    ("tone_mapping", {"exposure": 17}, ["exposure"]),
    ("tone_mapping", {"white": 0}, ["white"]),
    ("bloom", {"radius": 17}, ["radius"]),
    ("bloom", {"threshold": -0.5}, ["threshold"]),
    ("bloom", {"intensity": True}, ["intensity"]),
    ("convolution", {"bias": 2}, ["bias"]),
    ("stencil", {"areas": [{"effect": "ripple"}], "ripple_wavelength": 0}, ["ripple_wavelength"]),
]


@pytest.mark.parametrize(("technique", "params", "field"), BAD)
def test_bad_parameters_name_the_field(client, technique, params, field):
    r = render(client, [{"technique": technique, "params": params}])
    assert r.status_code == 422, r.text
    assert POST + ["params", *field] in locs(r)


@pytest.mark.parametrize(
    ("change", "loc"),
    [
        ({"hdr": "rgb10"}, ["body", "hdr"]),
        ({"scene": {"lights": [{"intensity": -1}]}}, ["body", "scene", "lights", 0, "intensity"]),
    ],
)
def test_bad_hdr_settings_name_the_field(client, change, loc):
    r = client.post("/api/render", json={"size": [32, 32], **change})
    assert r.status_code == 422, r.text
    assert loc in locs(r)


def test_an_hdr_chain_renders_through_the_worker(client):
    post = [{"technique": "bloom"}, {"technique": "tone_mapping"}]
    body = {"size": [32, 32], "hdr": "rgba16f", "post": post}
    r = client.post("/api/render", json=body, params={"target": "bloom.bright"})
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
    assert client.post("/api/render", json=body).status_code == 200
