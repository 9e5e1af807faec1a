"""Where a frame's time goes: the readback is reported apart from the render
it is part of, the job in the worker and the round trip (the job with its pipe) come with
every REST frame and every streamed frame, consistent with the parts inside it."""

from __future__ import annotations

import json

from .helpers import ortho_sphere
from .streamutil import ORIGIN, URL, receive_frame, state, stream_app

KEYS = ("render", "readback", "encode", "worker", "roundtrip")


def check_phases(
    render: float, readback: float, encode: float, worker: float, roundtrip: float
) -> None:
    assert 0 < readback <= render
    assert encode > 0
    # rounded to 0.01 ms each: the job in the worker holds the render and the encode, and the
    # round trip (the job with its pipe) holds the job
    assert worker + 0.02 >= render + encode
    assert roundtrip + 0.01 >= worker


def test_renderer_times_its_readback(renderer):
    frame = renderer.render(ortho_sphere({"threshold": 0.5}, size=64))
    assert 0 < frame.readback_ms <= frame.render_ms


def test_a_rest_frame_names_its_phases(client):
    preset = ortho_sphere({"threshold": 0.4}, size=64).model_dump(mode="json")
    reply = client.post("/api/render", json=preset)
    assert reply.status_code == 200, reply.text
    h = reply.headers
    check_phases(*(float(h[f"x-{k}-ms"]) for k in KEYS))


def test_a_streamed_frame_names_its_phases(tmp_path):
    with stream_app(tmp_path) as c, c.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()  # hello
        ws.send_text(json.dumps(state(1)))
        meta, _ = receive_frame(ws)
        check_phases(*(meta[f"{k}_ms"] for k in KEYS))
