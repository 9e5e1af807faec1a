"""Local-server hardening: one allowed Host, an origin-form target, per-launch token,
WebSocket Origin check.

DNS rebinding makes a hostile page same-origin with us unless the Host header is checked;
Starlette's TrustedHostMiddleware mis-parses '[::1]:8000', so this is a small ASGI middleware of
our own that covers both http and websocket scopes.
"""

from __future__ import annotations

import json
import secrets
from collections.abc import Iterable
from urllib.parse import urlsplit

from starlette.types import ASGIApp, Receive, Scope, Send

LOOPBACK_HOSTS = ("localhost", "127.0.0.1", "[::1]")


def split_host(host: str) -> str:
    """'example:8000' -> 'example', '[::1]:8000' -> '[::1]', lower-cased."""
    host = host.strip().lower()
    if host.startswith("["):
        end = host.find("]")
        return host[: end + 1] if end > 0 else host
    return host.rsplit(":", 1)[0] if host.count(":") == 1 else host


class HostAllowList:
    def __init__(self, app: ASGIApp, allowed: Iterable[str]) -> None:
        self.app = app
        self.allowed = {split_host(h) for h in (*LOOPBACK_HOSTS, *allowed)}

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        problem = self.refusal(scope)
        if problem is None:
            await self.app(scope, receive, send)
            return
        if scope["type"] == "websocket":
            await send({"type": "websocket.close", "code": 1008, "reason": problem})
            return
        # The API's one error shape (server/api/errors.py), built here without FastAPI.
        body = json.dumps({"detail": {"error": "bad_host", "message": problem}}).encode()
        await send(
            {
                "type": "http.response.start",
                "status": 400,
                "headers": [
                    (b"content-type", b"application/json"),
                    (b"content-length", str(len(body)).encode()),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})

    def refusal(self, scope: Scope) -> str | None:
        """Why this request is refused, or None. Exactly one Host header: with two, the
        allow-list and Starlette could each read a different one. An origin-form target
        ('/path'): an absolute-form one ('http://evil.example/path') names another server."""
        hosts = [v for k, v in scope.get("headers") or [] if k.lower() == b"host"]
        if len(hosts) != 1:
            return f"exactly one Host header is required, got {len(hosts)}"
        host = split_host(hosts[0].decode("latin-1"))
        if host not in self.allowed:
            return f"Host header {host!r} is not allowed (see TOONLAB_ALLOWED_HOSTS)"
        raw = scope.get("raw_path") or scope.get("path", "").encode("latin-1", "replace")
        if not origin_form(raw, scope.get("method", "GET")):
            return "the request target must be a path ('/...'), not an absolute URL"
        return None


def origin_form(target: bytes, method: bytes | str) -> bool:
    """A request target is a path ('/...'), or '*' for OPTIONS; never an absolute URL."""
    if isinstance(method, str):
        method = method.encode("latin-1")
    return target.startswith(b"/") or (target == b"*" and method == b"OPTIONS")


def http_protocol() -> type | str:
    """The ``http`` for uvicorn: its httptools protocol refusing absolute-form targets with a
    400. httptools hands the application only the path of 'GET http://evil.example/x', so the
    middleware cannot see it; h11 (the fallback) hands over the whole target, which it refuses."""
    try:
        from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol
    except ImportError:  # pragma: no cover - uvicorn[standard] brings httptools
        return "h11"

    class OriginFormHttpTools(HttpToolsProtocol):
        refused: str | None = None

        def on_headers_complete(self) -> None:
            if not origin_form(self.url, self.parser.get_method()):
                self.refused = "the request target must be a path ('/...'), not an absolute URL"
                raise ValueError(self.refused)  # the parser turns it into a 400 and closes
            super().on_headers_complete()

        def send_400_response(self, msg: str) -> None:
            super().send_400_response(self.refused or msg)

    return OriginFormHttpTools


def new_token() -> str:
    return secrets.token_urlsafe(24)


def tokens_match(given: str | None, expected: str) -> bool:
    return given is not None and secrets.compare_digest(given.encode(), expected.encode())


def origin_allowed(origin: str | None, host: str | None) -> bool:
    """A WebSocket's Origin must be this server itself (same host and port as Host)."""
    if not origin or not host:
        return False
    parts = urlsplit(origin)
    if parts.scheme not in ("http", "https") or not parts.netloc:
        return False
    return parts.netloc.lower() == host.strip().lower()
