"""Many streams and requests at once: a stream waits with one job at most and renders its
newest state when its turn comes; however many pages stream, REST requests are served."""

from __future__ import annotations

import json
import random
import threading
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import ExitStack

import numpy as np
import pytest
from fastapi.testclient import TestClient

from server.api.turns import REQUEST
from server.render.png import decode_png

from .helpers import TOKEN, ortho_sphere, wait_until
from .streamutil import ORIGIN, URL, receive_frame, state, stream_app

STREAMS = 24  # more than the 16 requests the service lets wait
OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


@pytest.fixture(scope="module")
def stream_client(tmp_path_factory) -> Iterator[TestClient]:
    with stream_app(tmp_path_factory.mktemp("stream-load")) as c:
        yield c


class HeldWorker:
    """Holds the worker's turn, as a long render would, until released: jobs queue meanwhile."""

    def __init__(self, client: TestClient) -> None:
        self.client = client
        self.turns = client.app.state.render.turns

    def __enter__(self) -> HeldWorker:
        self.client.portal.call(self.turns._acquire, REQUEST)
        return self

    def release(self) -> None:
        if self.turns is not None:
            self.client.portal.call(self.turns._release)
            self.turns = None

    def __exit__(self, *exc: object) -> None:
        self.release()


def thresholds_rendered(client: TestClient, monkeypatch) -> list[float]:  # noqa: ANN001
    """The threshold of each render the worker is asked for, in order."""
    pool = client.app.state.render.pool
    real, seen = pool.call_async, []

    async def call(job, deadline=None):  # noqa: ANN001, ANN202
        if job["op"] == "render":
            seen.append(job["preset"]["material"]["params"]["threshold"])
        return await real(job, deadline)

    monkeypatch.setattr(pool, "call_async", call)
    return seen


def rest_calls(client: TestClient) -> list:
    """A render, an upload and /api/gl: each of them goes through the worker."""
    small = ortho_sphere({}, size=32).model_dump(mode="json")
    return [
        lambda: client.post("/api/render", json=small),
        lambda: client.post(
            "/api/meshes",
            params={"filename": "tri.obj"},
            content=OBJ,
            headers={**TOKEN, "content-type": "application/octet-stream"},
        ),
        lambda: client.get("/api/gl"),
    ]


def test_a_queued_stream_renders_its_newest_state_when_its_turn_comes(stream_client, monkeypatch):
    """States 1..8 arrive while the stream waits for the worker: it waits with one job, and
    that job renders state 8; state 1 is never rendered (latest wins in the queue too)."""
    rendered = thresholds_rendered(stream_client, monkeypatch)
    turns = stream_client.app.state.render.turns
    with (
        stream_client.websocket_connect(URL, headers=ORIGIN) as ws,
        HeldWorker(stream_client) as held,
    ):
        ws.receive_text()
        for seq in range(1, 9):
            ws.send_text(json.dumps(state(seq, threshold=0.1 * seq)))
        [session] = stream_client.app.state.hub.sessions
        assert wait_until(lambda: session.pending is not None and session.pending["seq"] == 8)
        assert turns.waiting == 1  # this stream's one job
        held.release()
        meta, _ = receive_frame(ws)
        assert meta["seq"] == 8
        assert rendered == [pytest.approx(0.8)]
        ws.send_text(json.dumps({"type": "ack", "seq": 8, "frame": meta["frame"]}))


def test_requests_are_served_while_more_streams_wait_than_the_request_cap(stream_client):
    """24 streams each wait with a job while the worker is busy (more than the 16 requests the
    cap allows); a render, an upload and /api/gl asked then still wait their turn (no 503),
    and every stream gets its frame."""
    turns = stream_client.app.state.render.turns
    with ExitStack() as stack, ThreadPoolExecutor(3) as requests:
        sockets = [
            stack.enter_context(stream_client.websocket_connect(URL, headers=ORIGIN))
            for _ in range(STREAMS)
        ]
        held = stack.enter_context(HeldWorker(stream_client))
        for i, ws in enumerate(sockets):
            ws.receive_text()
            ws.send_text(json.dumps(state(1, threshold=0.02 * (i + 1))))
        assert wait_until(lambda: turns.waiting == STREAMS)
        futures = [requests.submit(call) for call in rest_calls(stream_client)]
        assert wait_until(lambda: turns.waiting == STREAMS + 3 or any(f.done() for f in futures))
        early = [f.result().status_code for f in futures if f.done()]
        assert early == [], f"answered while queued behind {STREAMS} streams: {early}"
        held.release()
        assert [f.result(timeout=60).status_code for f in futures] == [200, 201, 200]
        for ws in sockets:
            meta, _ = receive_frame(ws)
            assert meta["seq"] == 1


def test_twenty_four_pages_streaming_do_not_lock_out_requests(stream_client):
    """24 pages stream at once (a state the moment the last frame came, then its ack) while
    requests come one after another: every request is served and every stream gets all its
    frames."""
    rounds = 4
    with ExitStack() as stack:
        sockets = [
            stack.enter_context(stream_client.websocket_connect(URL, headers=ORIGIN))
            for _ in range(STREAMS)
        ]
        for ws in sockets:
            ws.receive_text()
        done = threading.Event()

        def page(i: int, ws) -> list[int]:  # noqa: ANN001
            seqs = []
            for seq in range(1, rounds + 1):
                ws.send_text(json.dumps(state(seq, threshold=0.1 + 0.02 * i + 0.01 * seq)))
                meta, _ = receive_frame(ws)
                seqs.append(meta["seq"])
                ws.send_text(json.dumps({"type": "ack", "seq": seq, "frame": meta["frame"]}))
            return seqs

        with ThreadPoolExecutor(STREAMS) as pages:
            streams = [pages.submit(page, i, ws) for i, ws in enumerate(sockets)]
            threading.Thread(
                target=lambda: ([s.exception() for s in streams], done.set()), daemon=True
            ).start()
            codes = []
            calls = rest_calls(stream_client)
            while not done.is_set() and len(codes) < 60:
                codes.append(calls[len(codes) % 3]().status_code)
            results = [s.result(timeout=120) for s in streams]
    assert codes and set(codes) <= {200, 201}, codes
    assert results == [list(range(1, rounds + 1))] * STREAMS


THRESHOLDS = (0.2, 0.5, 0.8)


def test_under_load_frames_come_in_order_each_shows_its_state_and_the_last_state_wins(
    stream_client,
):
    """Pages sending bursts of states, acking late or at once (seeded), beside requests:
    on each page the frames' seqs only grow, a frame's image is the render of the state its
    seq names, and the last state always gets a frame."""
    small = {t: state(0, threshold=t)["preset"] for t in THRESHOLDS}
    expected = {}
    for t, body in small.items():
        r = stream_client.post("/api/render", json=body)
        assert r.status_code == 200
        expected[t] = decode_png(r.content)
    pages_n, bursts = 6, 8

    def page(i: int, ws) -> int:  # noqa: ANN001
        rng = random.Random(1000 + i)
        sent: dict[int, float] = {}
        seq = last_frame = frames = 0

        def burst() -> None:
            nonlocal seq
            for _ in range(rng.randint(1, 4)):
                seq += 1
                sent[seq] = rng.choice(THRESHOLDS)
                ws.send_text(json.dumps(state(seq, threshold=sent[seq])))

        for _ in range(bursts):
            burst()
            while last_frame != seq:
                meta, img = receive_frame(ws)
                assert meta["seq"] > last_frame, (i, meta["seq"], last_frame)
                assert np.array_equal(img, expected[sent[meta["seq"]]]), (i, meta["seq"])
                last_frame, frames = meta["seq"], frames + 1
                if rng.random() < 0.3:
                    burst()  # more states while this frame is unacknowledged
                ws.send_text(
                    json.dumps({"type": "ack", "seq": meta["seq"], "frame": meta["frame"]})
                )
        return frames

    with ExitStack() as stack, ThreadPoolExecutor(pages_n) as pool:
        sockets = [
            stack.enter_context(stream_client.websocket_connect(URL, headers=ORIGIN))
            for _ in range(pages_n)
        ]
        for ws in sockets:
            ws.receive_text()
        pages = [pool.submit(page, i, ws) for i, ws in enumerate(sockets)]
        codes = []
        calls = rest_calls(stream_client)
        while not all(p.done() for p in pages) and len(codes) < 30:
            codes.append(calls[len(codes) % 3]().status_code)
        frames = [p.result(timeout=120) for p in pages]
    assert set(codes) <= {200, 201}, codes
    assert all(f >= bursts for f in frames), frames
