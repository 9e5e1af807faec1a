"""format=json-probe on a float target holding ±Inf or NaN: the values come
back as JSON can say them, the strings "inf", "-inf" and "nan", never a 500."""

from __future__ import annotations

import math

import pytest


def probe(client, body, x=16, y=16, target="final"):
    return client.post(f"/api/render?format=json-probe&x={x}&y={y}&target={target}", json=body)


def kernel(value):
    return {
        "size": [32, 32],
        "hdr": "rgba32f",
        "post": [{"technique": "convolution", "params": {"kernel": [[value]]}}],
    }


@pytest.mark.parametrize(("value", "word"), [(1e308, "inf"), (-1e308, "-inf")])
def test_a_float_target_past_float32_probes_as_strings(client, value, word):
    # 1e308 is a float64; as a float32 uniform it is +Inf, and every lit channel with it.
    answer = probe(client, kernel(value))
    assert answer.status_code == 200, answer.text
    got = answer.json()
    assert got["precision"] == "float32"
    assert word in got["rgba"]
    assert all(v in ("inf", "-inf", "nan") or math.isfinite(v) for v in got["rgba"])


def test_the_scene_target_of_the_same_preset_stays_numbers(client):
    got = probe(client, kernel(1e308), target="color").json()
    assert all(isinstance(v, float) and math.isfinite(v) for v in got["rgba"])


def test_json_numbers_writes_each_non_finite_float_as_a_string():
    from server.api.routes.render import json_numbers

    value = {"a": [math.inf, -math.inf, math.nan, 1.5, 2], "b": {"c": math.nan}, "d": "x"}
    assert json_numbers(value) == {"a": ["inf", "-inf", "nan", 1.5, 2], "b": {"c": "nan"}, "d": "x"}
