"""The live preview WebSocket: security, frames, latest-wins, errors, hot reload."""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterator

import numpy as np
import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from server.config import REPO_ROOT
from server.render.png import decode_png

from .helpers import ortho_sphere, threaded, wait_until
from .streamutil import BASE, ORIGIN, URL, next_message, receive_frame, state, stream_app


@pytest.fixture(scope="module")
def stream_client(tmp_path_factory) -> Iterator[TestClient]:
    with stream_app(tmp_path_factory.mktemp("stream")) as c:
        yield c


def test_handshake_refused_for_another_origin_or_no_token(stream_client):
    for headers, url in (
        ({"origin": "http://evil.example"}, URL),
        ({"origin": "http://127.0.0.1:9999"}, URL),
        ({}, URL),
        (ORIGIN, BASE),
        (ORIGIN, BASE + "?token=wrong"),
    ):
        with (
            pytest.raises(WebSocketDisconnect) as info,
            stream_client.websocket_connect(url, headers=headers) as ws,
        ):
            ws.receive_text()
        assert info.value.code == 1008, (headers, url)
        assert "Host" not in info.value.reason  # refused for the origin or token itself


def test_state_gives_a_frame(stream_client):
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        assert json.loads(ws.receive_text()) == {"type": "hello", "server": "toonlab"}
        ws.send_text(json.dumps(state(1)))
        meta, img = receive_frame(ws)
        assert meta["seq"] == 1 and meta["target"] == "final"
        assert (meta["width"], meta["height"]) == (48, 48) and img.shape == (48, 48, 3)
        assert meta["render_ms"] > 0 and "programs_compiled" in meta["built"]
        ws.send_text(json.dumps({"type": "ack", "seq": 1}))
        ws.send_text(json.dumps(state(2, target="normal")))
        meta, normal = receive_frame(ws)
        assert meta["target"] == "normal" and not np.array_equal(img, normal)


def test_latest_state_wins_and_one_frame_in_flight(stream_client):
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()  # hello
        for seq in range(1, 9):  # a fast slider drag, no acks
            ws.send_text(json.dumps(state(seq, threshold=0.1 * seq)))
        first, _ = receive_frame(ws)
        time.sleep(0.5)  # everything is received; nothing more may render until the ack
        ws.send_text(json.dumps({"type": "ack", "seq": first["seq"]}))
        second, img = receive_frame(ws)
        assert second["seq"] == 8  # the states in between were never rendered
        ws.send_text(json.dumps({"type": "ack", "seq": 8}))
        ws.send_text(json.dumps(state(9, threshold=0.8)))
        third, img9 = receive_frame(ws)
        assert third["seq"] == 9 and np.array_equal(img, img9)  # same threshold, same image


def test_errors_keep_the_stream_alive(stream_client):
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        bad = state(1)
        bad["preset"]["material"]["params"]["threshold"] = 9
        ws.send_text(json.dumps(bad))
        err = next_message(ws)
        assert err["type"] == "error" and err["status"] == 422 and err["seq"] == 1
        assert err["detail"][0]["loc"] == ["preset", "material", "params", "threshold"]
        broken = state(2)
        broken["preset"]["shaders"] = {"cel/cel.frag": "#version 330 core\nvoid main() { x; }\n"}
        ws.send_text(json.dumps(broken))
        err = next_message(ws)
        assert err["status"] == 422 and err["detail"]["error"] == "shader"
        assert (err["detail"]["errors"][0]["file"], err["detail"]["errors"][0]["line"]) == (
            "cel/cel.frag",
            2,
        )
        ws.send_text("not json")
        assert next_message(ws)["status"] == 400
        ws.send_text(json.dumps({"type": "dance"}))
        assert next_message(ws)["status"] == 400
        ws.send_text(json.dumps(state(3, target="nope")))
        assert next_message(ws)["detail"][0]["loc"] == ["query", "target"]
        # What once ended the session's render loop (float(10**400) overflows) or its
        # receive loop (JSON nested past the recursion limit): each is a clear answer now.
        ws.send_text(json.dumps(state(5, time=10**400)))
        err = next_message(ws)
        assert (err["seq"], err["status"], err["detail"][0]["loc"]) == (5, 422, ["time"])
        ws.send_text("[" * 100_000 + "]" * 100_000)
        err = next_message(ws)
        assert err["status"] == 400 and "not JSON" in err["detail"]
        for seq in (None, "7", True, 1.5):  # frames are ordered and acked by it
            bad_seq = state(0)
            bad_seq["seq"] = seq
            ws.send_text(json.dumps(bad_seq))
            err = next_message(ws)
            assert err["status"] == 400 and "'seq'" in err["detail"], seq
        ws.send_text(json.dumps(state(6)))
        meta, _ = receive_frame(ws)
        assert meta["seq"] == 6


def test_an_unexpected_failure_is_reported_and_the_next_state_still_renders(
    stream_client, monkeypatch
):
    pool = stream_client.app.state.render.pool
    real = pool.call_async
    calls = []

    async def flaky(job, deadline=None):
        calls.append(job["op"])
        if len(calls) == 1:
            raise RuntimeError("boom")
        return await real(job, deadline)

    monkeypatch.setattr(pool, "call_async", flaky)
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        ws.send_text(json.dumps(state(1)))
        err = next_message(ws)
        assert (err["type"], err["seq"], err["status"]) == ("error", 1, 500)
        assert "boom" in err["detail"]
        ws.send_text(json.dumps(state(2)))
        meta, _ = receive_frame(ws)
        assert meta["seq"] == 2
    assert calls == ["render", "render"]


def test_shader_file_change_reaches_the_page_and_rerenders(stream_client):
    shaders = stream_client.app.state.settings.shaders_dir
    frag = shaders / "cel" / "cel.frag"
    original = frag.read_text()
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        ws.send_text(json.dumps(state(1)))
        meta, before = receive_frame(ws)
        ws.send_text(json.dumps({"type": "ack", "seq": 1}))
        time.sleep(0.3)  # let the watcher settle on the current files
        try:
            frag.write_text(
                original.replace("frag_color = vec4(color", "frag_color = vec4(vec3(1.0) - color")
            )
            changed = next_message(ws, kinds=("changed",))
            assert changed == {"type": "changed", "kind": "shader", "path": "cel/cel.frag"}
            meta, after = receive_frame(ws)  # re-rendered without a new state
            assert meta["seq"] == 1 and not np.array_equal(before, after)
        finally:
            frag.write_text(original)


def test_preset_file_change_is_announced(stream_client):
    folder = stream_client.app.state.settings.presets_dir
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        time.sleep(0.3)
        text = (folder / "cel-two-tone-teapot.json").read_text()
        (folder / "cel-two-tone-teapot.json").write_text(text.replace("Two-tone", "Two tone"))
        changed = next_message(ws, kinds=("changed",))
        while changed["kind"] != "preset":  # a shader restored by the previous test
            changed = next_message(ws, kinds=("changed",))
        assert changed == {"type": "changed", "kind": "preset", "path": "cel-two-tone-teapot"}


def test_custom_uniforms_from_edited_glsl(stream_client):
    source = (REPO_ROOT / "shaders" / "cel" / "cel.frag").read_text()
    edited = source.replace(
        "out vec4 frag_color;", "out vec4 frag_color;\nuniform float u_gain; // @range 0 1 1"
    ).replace("frag_color = vec4(color", "frag_color = vec4(u_gain * color")
    body = ortho_sphere({}, size=32).model_dump(mode="json")
    body["shaders"] = {"cel/cel.frag": edited}
    dark = stream_client.post("/api/render", json={**body, "uniforms": {"u_gain": 0.0}})
    lit = stream_client.post("/api/render", json={**body, "uniforms": {"u_gain": 1.0}})
    assert dark.status_code == lit.status_code == 200
    assert decode_png(dark.content).max() == 0 and decode_png(lit.content).max() > 100
    wrong = stream_client.post("/api/render", json={**body, "uniforms": {"u_gain": [1, 2]}})
    assert wrong.status_code == 422 and "u_gain" in wrong.json()["detail"]["message"]
    bad_name = stream_client.post("/api/render", json={**body, "uniforms": {"1x": 1}})
    assert bad_name.status_code == 422 and bad_name.json()["detail"]["errors"][0]["loc"] == [
        "body",
        "uniforms",
    ]


def test_shader_listing_and_source(stream_client):
    files = stream_client.get("/api/shaders").json()["files"]
    kinds = {f["path"]: f["kind"] for f in files}
    assert kinds["cel/cel.frag"] == "stage" and kinds["lib/scene.glsl"] == "include"
    r = stream_client.get("/api/shaders/cel/cel.frag")
    assert r.status_code == 200 and r.text.startswith("#version 330 core")
    assert stream_client.get("/api/shaders/../server/config.py").status_code in (404, 422)
    assert stream_client.get("/api/shaders/lib/nope.glsl").status_code == 404
    assert stream_client.get("/api/shaders/lib%2F..%2F..%2Fpyproject.toml").status_code == 422


def test_next_frame_is_rendered_ahead_while_one_is_in_flight(stream_client):
    """The state that arrives while a frame is unacknowledged is rendered at once and held;
    the ack releases it without another render (it is sent before any new state comes)."""
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        ws.send_text(json.dumps(state(1, threshold=0.2)))
        receive_frame(ws)
        ws.send_text(json.dumps(state(2, threshold=0.7)))
        [session] = stream_client.app.state.hub.sessions
        assert wait_until(lambda: session.held is not None)  # the render, not a fixed time
        assert session.held[0]["seq"] == 2
        assert session.in_flight == 1  # still only one frame on its way
        ws.send_text(json.dumps({"type": "ack", "seq": 1}))
        meta, _ = receive_frame(ws)
        assert meta["seq"] == 2 and session.held is None


def test_a_held_frame_never_follows_a_newer_one(stream_client, monkeypatch):
    """Frame 1 is on its way, 2 is rendered ahead and held, and the ack for 1 arrives while 3
    renders: 3 goes straight out, and 2 must be dropped, not sent after 3 (seen in the browser:
    an old image put back on screen after the drag that moved past it)."""
    started = {seq: threading.Event() for seq in (1, 2, 3, 4)}
    release_3 = threading.Event()

    def render(job, deadline=None):  # the worker, in the thread the service calls it in
        seq = round(job["preset"]["material"]["params"]["threshold"] * 10)
        started[seq].set()
        if seq == 3:
            release_3.wait(10)
        png = b"frame %d" % seq
        return {
            "render_ms": 1.0,
            "encode_ms": 1.0,
            "built": {},
            "width": 1,
            "height": 1,
            "png": png,
        }

    monkeypatch.setattr(stream_client.app.state.render.pool, "call_async", threaded(render))
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        ws.send_text(json.dumps(state(1, threshold=0.1)))
        assert next_message(ws)["seq"] == 1
        assert ws.receive_bytes() == b"frame 1"
        ws.send_text(json.dumps(state(2, threshold=0.2)))
        assert started[2].wait(5)
        ws.send_text(json.dumps(state(3, threshold=0.3)))
        assert started[3].wait(5)  # 2 is rendered and held; 3 is rendering
        [session] = stream_client.app.state.hub.sessions
        assert session.held is not None and session.held[0]["seq"] == 2
        ws.send_text(json.dumps({"type": "ack", "seq": 1}))
        wait_until(lambda: session.in_flight is None)
        release_3.set()
        assert next_message(ws)["seq"] == 3
        assert ws.receive_bytes() == b"frame 3"
        ws.send_text(json.dumps({"type": "ack", "seq": 3}))
        ws.send_text(json.dumps(state(4, threshold=0.4)))
        meta = next_message(ws)
        assert meta["seq"] == 4, f"frame {meta['seq']} came after frame 3"
        assert ws.receive_bytes() == b"frame 4"


def test_an_unacknowledged_frame_is_given_up_on_even_while_states_keep_coming(
    stream_client, monkeypatch
):
    """A page that stops acking (a hung paint) but keeps sending states is not waited on
    forever: the ack deadline counts from when the frame was sent, not from the last state."""
    import server.api.stream as stream_module

    monkeypatch.setattr(stream_module, "ACK_TIMEOUT_S", 0.5)
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        ws.send_text(json.dumps(state(1, threshold=0.2)))
        receive_frame(ws)  # never acked
        [session] = stream_client.app.state.hub.sessions
        seq = 2
        start = time.monotonic()
        while time.monotonic() - start < 3.0 and session.in_flight == 1:
            ws.send_text(json.dumps(state(seq, threshold=0.2 + 0.01 * seq)))  # every 0.1 s
            seq += 1
            time.sleep(0.1)
        assert session.in_flight != 1, "still waiting for the ack of frame 1 after 3 s"
        meta, _ = receive_frame(ws)
        assert meta["seq"] > 1


def test_a_draft_state_renders_without_multisampling_and_says_so(stream_client):
    msaa = ortho_sphere({"threshold": 0.4}, size=64).model_dump(mode="json")
    msaa["samples"] = 4
    single = {**msaa, "samples": 1}
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        ws.send_text(json.dumps({"type": "state", "seq": 1, "preset": msaa, "draft": True}))
        meta, draft = receive_frame(ws)
        assert meta["draft"] is True
        ws.send_text(json.dumps({"type": "ack", "seq": 1}))
        ws.send_text(json.dumps({"type": "state", "seq": 2, "preset": msaa}))
        meta, full = receive_frame(ws)
        assert meta["draft"] is False
        ws.send_text(json.dumps({"type": "ack", "seq": 2}))
        # Already single-sampled: nothing to save, so not a draft.
        ws.send_text(json.dumps({"type": "state", "seq": 3, "preset": single, "draft": True}))
        meta, _ = receive_frame(ws)
        assert meta["draft"] is False
    one = decode_png(stream_client.post("/api/render", json=single).content)
    four = decode_png(stream_client.post("/api/render", json=msaa).content)
    assert np.array_equal(draft, one) and np.array_equal(full, four)
    assert not np.array_equal(one, four)  # the edges differ: multisampling did something


def test_a_late_ack_does_not_release_a_second_sending_of_the_same_state(stream_client, monkeypatch):
    """Frame for state 1 sent; its ack is late (given up on); a shader file change re-renders
    state 1 and sends it again. The late ack of the first sending must not count for the
    second: frames carry their own number, and the page acks that."""
    import server.api.stream as stream_module

    monkeypatch.setattr(stream_module, "ACK_TIMEOUT_S", 0.3)
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        ws.send_text(json.dumps(state(1)))
        first, _ = receive_frame(ws)
        [session] = stream_client.app.state.hub.sessions
        assert wait_until(lambda: session.in_flight is None)  # the ack deadline passes
        monkeypatch.setattr(stream_module, "ACK_TIMEOUT_S", 30.0)  # from now on, wait for acks
        stream_client.portal.call(session.rerender)
        second, _ = receive_frame(ws)
        assert second["seq"] == first["seq"] == 1 and second["frame"] > first["frame"]
        ws.send_text(json.dumps({"type": "ack", "seq": 1, "frame": first["frame"]}))  # late
        ws.send_text(json.dumps(state(2)))
        time.sleep(0.3)
        assert session.in_flight == 1 and session.in_flight_frame == second["frame"]
        ws.send_text(json.dumps({"type": "ack", "seq": 1, "frame": second["frame"]}))
        meta, _ = receive_frame(ws)
        assert meta["seq"] == 2


def test_an_ack_with_a_malformed_frame_number_falls_back_to_its_seq(stream_client):
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        ws.send_text(json.dumps(state(1)))
        receive_frame(ws)
        [session] = stream_client.app.state.hub.sessions
        ws.send_text(json.dumps({"type": "ack", "seq": 1, "frame": "1"}))
        # Released by the seq: the 10 s deadline would not be over within 2 s.
        assert wait_until(lambda: session.in_flight is None, timeout=2.0)
        ws.send_text(json.dumps(state(2)))
        meta, _ = receive_frame(ws)
        assert meta["seq"] == 2
