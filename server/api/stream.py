"""The live preview stream: one WebSocket per page, latest state wins, one frame in flight.

The receive loop only records the newest state (each edit overwrites the pending slot) and
acks; the render loop renders the newest state and sends it once the previous frame has been
acknowledged, so a fast slider drag never builds a backlog (jupyter_rfb's pattern). To keep
the worker busy while a frame travels and is painted, one frame may be rendered ahead and held.
Rendering happens in the worker process; this module only waits on it.
"""

from __future__ import annotations

import asyncio
import json
import logging
from typing import Any

from fastapi import HTTPException, WebSocket, WebSocketDisconnect
from pydantic import ValidationError

from ..config import Settings
from ..preset import Preset, clean_errors
from ..worker.protocol import WorkerError
from .errors import http_error
from .render_service import RenderService
from .routes.render import check_renderable

log = logging.getLogger("toonlab.stream")

# A client that never acknowledges a frame is not waited for forever.
ACK_TIMEOUT_S = 10.0


class StreamSession:
    def __init__(self, ws: WebSocket, service: RenderService, settings: Settings) -> None:
        self.ws = ws
        self.service = service
        self.settings = settings
        self.pending: dict[str, Any] | None = None
        self.last_state: dict[str, Any] | None = None
        self.in_flight: int | None = None  # the seq of the frame on its way to the page
        # Which sending of it: a re-render (a shader file changed) sends the same seq again,
        # and a late ack for the first copy must not release the second.
        self.in_flight_frame = 0
        self.frames_sent = 0
        self.sent_at = 0.0  # loop time when the frame in flight was sent
        self.held: tuple[dict[str, Any], bytes] | None = None  # rendered ahead, awaiting an ack
        self.wake = asyncio.Event()
        # A frame is two messages (metadata, then PNG); nothing may come between them.
        self.send_lock = asyncio.Lock()
        self.closed = False

    async def run(self) -> None:
        await self.send_json({"type": "hello", "server": "toonlab"})
        renderer = asyncio.create_task(self._render_loop())
        try:
            await self._receive_loop()
        finally:
            self.closed = True
            renderer.cancel()
            await asyncio.gather(renderer, return_exceptions=True)

    def rerender(self) -> None:
        """A shader file changed on disk: render the last state again (unless a newer waits)."""
        if self.pending is None and self.last_state is not None:
            self.pending = self.last_state
            self.wake.set()

    async def send_json(self, message: dict[str, Any]) -> None:
        async with self.send_lock:
            await self.ws.send_text(json.dumps(message, separators=(",", ":")))

    # -- loops ------------------------------------------------------------------------------

    async def _receive_loop(self) -> None:
        while True:
            try:
                raw = await self.ws.receive()
            except (WebSocketDisconnect, RuntimeError):
                return
            if raw["type"] == "websocket.disconnect":
                return
            text = raw.get("text")
            if text is None:
                await self._error(None, 400, "send JSON text messages, not binary")
                continue
            try:
                message = json.loads(text)
                kind = message.get("type") if isinstance(message, dict) else None
            except (json.JSONDecodeError, RecursionError) as exc:  # RecursionError: [[[[…]]]]
                await self._error(None, 400, f"message is not JSON: {exc}")
                continue
            if kind == "state":
                if not _is_int(message.get("seq")):
                    # Frames are acked and ordered by it: without one, one-in-flight fails.
                    await self._error(None, 400, "a state needs 'seq', an integer that grows")
                    continue
                self.pending = message
                self.wake.set()
            elif kind == "ack":
                frame = message.get("frame")
                if self.in_flight is not None and (
                    frame == self.in_flight_frame
                    if _is_int(frame)
                    else message.get("seq") == self.in_flight
                ):
                    self.in_flight = None
                    self.wake.set()
            else:
                await self._error(
                    message.get("seq"), 400, f"unknown message type {kind!r}; send 'state' or 'ack'"
                )

    async def _render_loop(self) -> None:
        while not self.closed:
            await self._wait()
            if self.in_flight is None and self.held is not None:
                frame, self.held = self.held, None
                await self._send_frame(*frame)
                # No `continue`: a state that came meanwhile is rendered ahead now, not after
                # the ack for the frame just sent.
            if self.pending is None:
                continue
            # Render ahead: while the last frame is still on its way to the page, the next
            # state is already rendered and held, and sent the moment the ack comes. Still one
            # frame in flight, still latest wins (a newer state replaces a held frame).
            state, self.pending = self.pending, None
            try:
                result = await self._render(state)
            except Exception as exc:  # a bug must not end this session's renders silently
                log.exception("stream: state %s failed", state.get("seq"))
                await self._error(state.get("seq"), 500, f"internal error: {exc!r}")
                result = None
            if result is None or self.in_flight is None:
                # Whatever was held is older than this answer (an error or a frame) and must not
                # follow it: the ack may have come during this render, which then goes straight
                # out, and a held frame sent after it would put an old image back on screen.
                self.held = None
            if result is not None:
                if self.in_flight is None:
                    await self._send_frame(*result)
                else:
                    self.held = result
                    self.wake.set()  # re-check: the ack may have come during the render

    async def _wait(self) -> None:
        """Until something happens (a state, an ack); while a frame is unacknowledged, at most
        until ACK_TIMEOUT_S after it was sent, however many states come meanwhile."""
        if self.in_flight is None:
            await self.wake.wait()
        else:
            left = self.sent_at + ACK_TIMEOUT_S - asyncio.get_running_loop().time()
            try:
                await asyncio.wait_for(self.wake.wait(), max(left, 0.0))
            except TimeoutError:
                self.in_flight = None  # give up waiting for that ack
        self.wake.clear()

    async def _render(self, state: dict[str, Any]) -> tuple[dict[str, Any], bytes] | None:
        """(frame metadata, PNG) for a state, or None after sending the error it caused."""
        seq = state.get("seq")
        target = state.get("target") or "final"
        try:
            time = float(state.get("time") or 0.0)
            if not 0.0 <= time <= 1e6:
                raise ValueError
        except (TypeError, ValueError, OverflowError):  # float(10**400) overflows
            await self._error(
                seq,
                422,
                [{"loc": ["time"], "msg": "time must be seconds in 0..1e6", "type": "value_error"}],
            )
            return None
        try:
            preset = Preset.model_validate(state.get("preset") or {})
            check_renderable(preset, str(target), self.settings)
        except ValidationError as exc:
            errors = clean_errors(list(exc.errors()))
            await self._error(seq, 422, [{**e, "loc": ["preset", *e["loc"]]} for e in errors])
            return None
        except HTTPException as exc:
            await self._error(seq, exc.status_code, exc.detail)
            return None
        self.last_state = state
        # A draft (asked for while the user drags): the same state without multisampling, two
        # to three times faster on llvmpipe; the page asks for the full frame on release.
        draft = state.get("draft") is True and preset.samples > 1
        if draft:
            preset = preset.model_copy(update={"samples": 1})
        try:
            reply = await self.service.render(preset, str(target), time, interactive=True)
        except WorkerError as exc:
            http = http_error(exc)
            await self._error(seq, http.status_code, http.detail)
            return None
        meta = {
            "type": "frame",
            "seq": seq,
            "render_ms": round(reply["render_ms"], 2),
            "encode_ms": round(reply["encode_ms"], 2),
            "built": reply["built"],
            "width": reply["width"],
            "height": reply["height"],
            "target": target,
            "time": time,
            "draft": draft,
            "bytes": len(reply["png"]),
        }
        return meta, reply["png"]

    async def _send_frame(self, meta: dict[str, Any], png: bytes) -> None:
        if self.closed:
            return
        self.frames_sent += 1
        meta = {**meta, "frame": self.frames_sent}
        self.in_flight, self.in_flight_frame = meta["seq"], self.frames_sent
        self.sent_at = asyncio.get_running_loop().time()
        async with self.send_lock:
            await self.ws.send_text(json.dumps(meta, separators=(",", ":")))
            await self.ws.send_bytes(png)

    async def _error(self, seq: Any, status: int, detail: Any) -> None:
        # Logged so that a page stuck on an error can be explained from the server's log.
        log.info("stream: state %s answered %s: %s", seq, status, str(detail)[:300])
        if not self.closed:
            await self.send_json({"type": "error", "seq": seq, "status": status, "detail": detail})


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


class StreamHub:
    """The open streams, so that file changes reach every page."""

    def __init__(self) -> None:
        self.sessions: set[StreamSession] = set()

    async def broadcast(self, message: dict[str, Any], rerender: bool = False) -> None:
        for session in list(self.sessions):
            if rerender:
                session.rerender()
            try:
                await session.send_json(message)
            except Exception:  # a page that went away; its own loop will clean up
                self.sessions.discard(session)
