"""A cap on request bodies, enforced before anything reads them whole.

FastAPI reads and parses a JSON body before any dependency runs, so a 100 MB body would cost
hundreds of MB before a route could refuse it. This middleware refuses a body over the limit from
its Content-Length, and counts the bytes of a chunked one while they arrive: 413 in the one error
shape. JSON (and anything that is not an upload) is held to ``max_json_bytes``; octet-stream
uploads to ``max_upload_bytes``, and their routes hold them to their own, smaller limits.
"""

from __future__ import annotations

import json

from fastapi import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

UPLOAD_TYPE = b"application/octet-stream"


def too_large(limit: int, what: str) -> dict[str, str]:
    return {
        "error": "too_large",
        "message": f"the {what} is larger than the limit of {limit} bytes",
    }


class BodyLimit:
    def __init__(self, app: ASGIApp, max_json_bytes: int, max_upload_bytes: int) -> None:
        self.app = app
        self.max_json_bytes = max_json_bytes
        self.max_upload_bytes = max_upload_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = dict(scope.get("headers") or [])
        kind = headers.get(b"content-type", b"").split(b";")[0].strip().lower()
        if kind == UPLOAD_TYPE:
            limit, what = self.max_upload_bytes, "upload"
        else:
            limit, what = self.max_json_bytes, "JSON body (TOONLAB_MAX_JSON_BYTES)"
        declared = headers.get(b"content-length", b"").strip()
        if declared.isdigit() and int(declared) > limit:
            await self._refuse(send, too_large(limit, what))
            return
        received = 0

        async def counting_receive() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    # FastAPI lets an HTTPException from reading the body through untouched,
                    # so the app's handler answers it in the one error shape.
                    raise HTTPException(413, too_large(limit, what))
            return message

        await self.app(scope, counting_receive, send)

    @staticmethod
    async def _refuse(send: Send, detail: dict[str, str]) -> None:
        body = json.dumps({"detail": detail}).encode()
        await send(
            {
                "type": "http.response.start",
                "status": 413,
                "headers": [
                    (b"content-type", b"application/json"),
                    (b"content-length", str(len(body)).encode()),
                    (b"connection", b"close"),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})
