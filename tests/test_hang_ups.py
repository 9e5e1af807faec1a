"""A client that hangs up stops its work, against a real `toonlab serve` and
real sockets closed mid-request: a sheet stops after the cell in hand, a REST render still
queued and a stream's queued job never reach the worker.

Each case holds the worker with runaway renders, which the deadline ends by killing the worker:
`/healthz`'s `replacements` then counts exactly the runaway jobs that ran. A render sent after
the hang-up comes back only once every job queued before it has run, so the count read after it
is final; no test measures a duration.
"""

from __future__ import annotations

import asyncio
import json
import socket
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
import websockets

from server.devserver import DevServer, dev_server
from tests.helpers import ortho_sphere, run_async
from tests.test_worker import runaway_override

TOKEN = "hang-up-token"


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[DevServer]:
    tmp: Path = tmp_path_factory.mktemp("hang-ups")
    (tmp / "presets").mkdir()
    (tmp / "presets" / "runaway.json").write_text(json.dumps({**runaway(), "name": "runaway"}))
    env = {
        "TOONLAB_PRESETS_DIR": str(tmp / "presets"),
        "TOONLAB_UPLOADS_DIR": str(tmp / "uploads"),
        "TOONLAB_MESHES_DIR": str(tmp / "meshes"),
        "TOONLAB_CACHE_DIR": str(tmp / "cache"),
        "TOONLAB_JOB_DEADLINE_S": "1.5",
        "TOONLAB_TOKEN": TOKEN,
    }
    with dev_server(env, tmp / "server.log") as dev:
        yield dev


def runaway() -> dict:
    return {**ortho_sphere({}, size=256).model_dump(mode="json"), "shaders": runaway_override()}


def replacements(server: DevServer) -> int:
    return httpx.get(f"{server.url}/healthz", timeout=60).json()["replacements"]


def quick_render(server: DevServer) -> None:
    answer = httpx.post(f"{server.url}/api/render", json={"size": [32, 32]}, timeout=120)
    assert answer.status_code == 200, answer.text


def send(server: DevServer, path: str, body: dict | None) -> socket.socket:
    """A POST (a GET without a body) written on a raw socket, left open: the caller hangs up
    by closing it."""
    host = f"Host: 127.0.0.1:{server.port}\r\n"
    if body is None:
        data, head = b"", f"GET {path} HTTP/1.1\r\n{host}\r\n".encode()
    else:
        data = json.dumps(body).encode()
        head = (
            f"POST {path} HTTP/1.1\r\n{host}"
            f"Content-Type: application/json\r\nContent-Length: {len(data)}\r\n\r\n"
        ).encode()
    s = socket.create_connection(("127.0.0.1", server.port), timeout=60)
    s.sendall(head + data)
    return s


def status_of(s: socket.socket) -> int:
    with s:
        return int(s.recv(4096).split(b"\r\n", 1)[0].split()[1])


def test_a_sheet_whose_client_hangs_up_stops_after_the_cell_in_hand(server):
    before = replacements(server)
    body = {
        "preset": runaway(),
        "params": [{"path": "material.params.threshold", "values": [0.3, 0.4, 0.5, 0.6]}],
        "cell_size": [256, 256],
    }
    client = send(server, "/api/sheet", body)
    time.sleep(0.8)  # the first cell is in the worker (its deadline is 1.5 s)
    client.close()
    # Queued behind the first cell; a second cell, if the sheet went on, queues behind this
    # one, and the second quick render behind that cell.
    quick_render(server)
    quick_render(server)
    assert replacements(server) - before <= 1


@pytest.mark.parametrize(
    ("path", "body"),
    [("/api/render", runaway()), ("/api/presets/runaway.png", None)],
    ids=["render", "thumbnail"],
)
def test_a_request_still_queued_when_its_client_hangs_up_never_runs(server, path, body):
    before = replacements(server)
    holder = send(server, "/api/render", runaway())  # holds the worker until its deadline
    time.sleep(0.3)
    queued = send(server, path, body)
    time.sleep(0.3)
    queued.close()
    quick_render(server)  # queued behind the holder, and behind the other if it stayed
    assert status_of(holder) == 504
    assert replacements(server) - before == 1


def test_a_streams_queued_job_leaves_with_its_page(server):
    before = replacements(server)
    holder = send(server, "/api/render", runaway())
    time.sleep(0.3)

    async def page() -> None:
        ws_url = server.url.replace("http", "ws") + f"/api/stream?token={TOKEN}"
        async with websockets.connect(ws_url, origin=server.url) as ws:
            assert json.loads(await ws.recv())["type"] == "hello"
            await ws.send(json.dumps({"type": "state", "seq": 1, "preset": runaway()}))
            await asyncio.sleep(0.3)

    run_async(page)
    # A stream's job goes before requests: had it stayed queued, it would run before this.
    quick_render(server)
    assert status_of(holder) == 504
    assert replacements(server) - before == 1
