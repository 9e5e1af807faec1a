"""One Host, one target: two Host headers, or an absolute-form request target
('GET http://evil.example/x'), are refused with 400 (HTTP) or a close (WebSocket). The
middleware is tested with raw ASGI scopes; the absolute form also against a real uvicorn, as
httptools hands the application only the path of such a target."""

from __future__ import annotations

import json
import socket
from collections.abc import Iterator
from pathlib import Path

import pytest

from server.api.security import HostAllowList
from server.devserver import DevServer, dev_server
from tests.helpers import run_async

WS_HEADERS = [
    (b"upgrade", b"websocket"),
    (b"connection", b"Upgrade"),
    (b"sec-websocket-key", b"dGhlIHNhbXBsZSBub25jZQ=="),
    (b"sec-websocket-version", b"13"),
    (b"origin", b"http://evil.example"),
]


def call(scope_type: str, headers: list, raw_path: bytes = b"/api/presets", method="GET"):
    """Run the middleware on one scope; what the inner app saw and what was sent."""
    seen: list[dict] = []
    sent: list[dict] = []

    async def app(scope, receive, send):
        seen.append(scope)

    async def receive():  # pragma: no cover - the middleware never reads
        return {"type": "http.disconnect"}

    async def send(message):
        sent.append(message)

    scope = {
        "type": scope_type,
        "method": method,
        "path": raw_path.decode("latin-1"),
        "raw_path": raw_path,
        "headers": headers,
    }
    # In a thread of its own: after a browser test, Playwright keeps a loop on this one.
    run_async(lambda: HostAllowList(app, [])(scope, receive, send))
    return seen, sent


GOOD = (b"host", b"127.0.0.1:8000")
EVIL = (b"host", b"evil.example")


@pytest.mark.parametrize("hosts", [[GOOD, EVIL], [EVIL, GOOD], [GOOD, GOOD], []])
def test_http_needs_exactly_one_allowed_host(hosts):
    seen, sent = call("http", hosts)
    assert not seen
    assert sent[0]["type"] == "http.response.start" and sent[0]["status"] == 400
    assert (b"content-type", b"application/json") in sent[0]["headers"]
    detail = json.loads(sent[1]["body"])["detail"]  # the API's one error shape
    assert detail["error"] == "bad_host" and "Host" in detail["message"]


@pytest.mark.parametrize("hosts", [[GOOD, EVIL], [EVIL, GOOD], []])
def test_websocket_needs_exactly_one_allowed_host(hosts):
    seen, sent = call("websocket", [*hosts, *WS_HEADERS])
    assert not seen
    assert (
        sent == [{"type": "websocket.close", "code": 1008, "reason": sent[0]["reason"]}]
        and "Host" in sent[0]["reason"]
    )


def test_one_allowed_host_passes():
    for scope_type in ("http", "websocket"):
        seen, sent = call(scope_type, [GOOD])
        assert len(seen) == 1 and not sent
    seen, _ = call("http", [GOOD], raw_path=b"*", method="OPTIONS")
    assert len(seen) == 1


@pytest.mark.parametrize(
    "target", [b"http://evil.example/api/presets", b"HTTP://127.0.0.1:8000/", b"api/presets"]
)
def test_absolute_form_target_is_refused_in_the_scope(target):
    """h11 passes the whole target on as the path: the middleware refuses it."""
    seen, sent = call("http", [GOOD], raw_path=target)
    assert not seen and sent[0]["status"] == 400 and b"absolute URL" in sent[1]["body"]
    seen, sent = call("websocket", [GOOD, *WS_HEADERS], raw_path=target)
    assert not seen and sent[0]["type"] == "websocket.close"


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[DevServer]:
    tmp: Path = tmp_path_factory.mktemp("real")
    env = {
        "TOONLAB_PRESETS_DIR": str(tmp / "presets"),
        "TOONLAB_UPLOADS_DIR": str(tmp / "uploads"),
        "TOONLAB_MESHES_DIR": str(tmp / "meshes"),
    }
    (tmp / "presets").mkdir()
    with dev_server(env, tmp / "server.log") as dev:
        yield dev


def raw_request(port: int, head: bytes) -> bytes:
    """Send one request head over a plain socket; the answer until close (or 5 s)."""
    with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
        s.sendall(head)
        chunks = []
        try:
            while chunk := s.recv(65536):
                chunks.append(chunk)
                if b"\r\n\r\n" in b"".join(chunks) and b"close" not in chunks[0].lower():
                    break
        except TimeoutError:
            pass
    return b"".join(chunks)


def status(answer: bytes) -> int:
    return int(answer.split(b"\r\n", 1)[0].split()[1])


def test_real_server_refuses_an_absolute_form_target(server):
    host = f"127.0.0.1:{server.port}".encode()
    ok = raw_request(server.port, b"GET /api/presets HTTP/1.1\r\nHost: " + host + b"\r\n\r\n")
    assert status(ok) == 200
    for target in (b"http://evil.example/api/presets", b"http://" + host + b"/api/presets"):
        head = b"GET " + target + b" HTTP/1.1\r\nHost: " + host + b"\r\nConnection: close\r\n\r\n"
        answer = raw_request(server.port, head)
        assert status(answer) == 400, answer[:200]
        assert b"absolute URL" in answer
        ws = b"".join(k + b": " + v + b"\r\n" for k, v in WS_HEADERS)
        head = b"GET http://evil.example/api/stream HTTP/1.1\r\nHost: " + host + b"\r\n" + ws
        assert status(raw_request(server.port, head + b"\r\n")) == 400


def test_real_server_refuses_two_host_headers(server):
    host = f"127.0.0.1:{server.port}".encode()
    for first, second in ((b"evil.example", host), (host, b"evil.example")):
        head = b"GET /healthz HTTP/1.1\r\nHost: " + first + b"\r\nHost: " + second
        answer = raw_request(server.port, head + b"\r\nConnection: close\r\n\r\n")
        assert status(answer) == 400, answer[:200]
        # A WebSocket handshake with a foreign Host first, then a hostile Origin.
        ws = b"".join(k + b": " + v + b"\r\n" for k, v in WS_HEADERS)
        head = b"GET /api/stream HTTP/1.1\r\nHost: " + first + b"\r\nHost: " + second + b"\r\n"
        answer = raw_request(server.port, head + ws + b"\r\n")
        assert status(answer) != 101, answer[:200]
