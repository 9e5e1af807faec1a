"""The live preview's WebSocket, /api/stream: see server/api/stream.py for the protocol."""

from __future__ import annotations

from fastapi import WebSocket

from ..security import origin_allowed, tokens_match
from ..stream import StreamSession
from .table import RouteTable

router = RouteTable()


@router.websocket("/api/stream")
async def stream(ws: WebSocket, token: str | None = None) -> None:
    """Live preview: see server/api/stream.py for the protocol."""
    state = ws.app.state
    if not origin_allowed(ws.headers.get("origin"), ws.headers.get("host")):
        await ws.close(code=1008, reason="Origin must be this server")
        return
    if not tokens_match(token, state.token):
        await ws.close(code=1008, reason="missing or wrong token")
        return
    await ws.accept()
    session = StreamSession(ws, state.render, state.settings)
    state.hub.sessions.add(session)
    try:
        await session.run()
    finally:
        state.hub.sessions.discard(session)
