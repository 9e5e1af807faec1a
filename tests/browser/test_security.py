"""The stream refuses other origins and missing tokens; writes need the token."""

from __future__ import annotations

import json

import httpx
import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from .pageutil import open_app


def _token(page, server) -> str:  # noqa: ANN001
    open_app(page, server)
    token = page.get_attribute('meta[name="toonlab-token"]', "content")
    assert token and "{{" not in token
    return token


def test_a_websocket_from_another_origin_is_refused(page, server) -> None:
    token = _token(page, server)
    # A page on another origin (served by interception) tries the stream with the real token.
    page.route(
        "http://evil.example/**",
        lambda route: route.fulfill(status=200, content_type="text/html", body="<h1>evil</h1>"),
    )
    page.goto("http://evil.example/")
    result = page.evaluate(
        """([url]) => new Promise((resolve) => {
          const ws = new WebSocket(url);
          let opened = false, messages = 0;
          ws.onopen = () => { opened = true; };
          ws.onmessage = () => { messages++; };
          ws.onclose = (e) => resolve({ opened, messages, code: e.code });
          setTimeout(() => resolve({ opened, messages, code: 'timeout' }), 8000);
        })""",
        [f"ws://127.0.0.1:{server.port}/api/stream?token={token}"],
    )
    assert result["opened"] is False and result["messages"] == 0, result


def _handshake(url: str, origin: str | None) -> object:
    """The first message of an accepted stream, or how the handshake was refused. (The sync
    client: Playwright's sync API already runs an event loop in this thread.)"""
    headers = {"Origin": origin} if origin else {}
    try:
        with connect(url, additional_headers=headers, open_timeout=10) as ws:
            return json.loads(ws.recv(timeout=10))
    except InvalidStatus as exc:
        return exc.response.status_code
    except ConnectionClosed as exc:
        return exc.rcvd.code if exc.rcvd else "closed"


@pytest.mark.parametrize(
    ("origin", "with_token", "accepted"),
    [
        ("same", True, True),
        ("http://evil.example", True, False),
        ("same", False, False),
        (None, True, False),
    ],
)
def test_stream_handshake_checks_origin_and_token(
    page, server, origin, with_token, accepted
) -> None:
    token = _token(page, server)
    url = f"ws://127.0.0.1:{server.port}/api/stream" + (f"?token={token}" if with_token else "")
    answer = _handshake(url, server.url if origin == "same" else origin)
    if accepted:
        assert isinstance(answer, dict) and answer.get("type") == "hello", answer
    else:
        assert answer in (403, 1008, "closed"), answer


def test_writes_need_the_token(page, server) -> None:
    token = _token(page, server)
    body = httpx.get(f"{server.url}/api/presets/cel-two-tone-teapot").json()
    put = f"{server.url}/api/presets/token-check"
    assert httpx.put(put, json=body).status_code == 403
    assert httpx.put(put, json=body, headers={"X-Toonlab-Token": "wrong"}).status_code == 403
    assert httpx.put(put, json=body, headers={"X-Toonlab-Token": token}).status_code in (200, 201)
    delete = httpx.delete(put, headers={"X-Toonlab-Token": token})
    assert delete.status_code == 204
