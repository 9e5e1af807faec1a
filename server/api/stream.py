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
import math
import sys
from dataclasses import dataclass
from typing import Any

from fastapi import WebSocket, WebSocketDisconnect
from pydantic import ValidationError

from ..config import Settings
from ..failures import Unrenderable, problem
from ..preset import Preset, clean_errors
from ..render_limits import MAX_TIME_S, TIME_RANGE_TEXT, check_renderable
from ..worker.protocol import WorkerError
from .errors import http_error
from .render_service import RenderArgs, RenderService

log = logging.getLogger("toonlab.stream")

# A client that never acknowledges a frame is not waited for forever.
ACK_TIMEOUT_S = 10.0
# How much of an unusable value an error message quotes back.
QUOTE_CHARS = 60


@dataclass(frozen=True, kw_only=True)
class Prepared(RenderArgs):
    """A state checked and ready for the worker, with what the frame reports of it."""

    seq: int
    state: dict[str, Any]
    draft: bool


@dataclass(frozen=True)
class Refusal:
    """A state that cannot be rendered: the error frame that answers it."""

    seq: int
    status: int
    detail: Any


def prepare(state: dict[str, Any], settings: Settings) -> Prepared | Refusal:
    """Check a state (a dict with an integer 'seq') field by field; never raises. Each field
    has one type: a wrong one is a 422 naming it, never a guess (`float("1")`, `str([1])`)."""
    seq = state["seq"]
    target = state.get("target")
    if target is None:
        target = "final"
    if not isinstance(target, str):
        return Refusal(seq, 422, [problem(["target"], "target must be a string, e.g. 'final'")])
    time = state.get("time")
    if time is None:
        time = 0.0
    # Compared before float(): an int like 10**400 would overflow it.
    if not _is_number(time) or not 0.0 <= time <= MAX_TIME_S:
        msg = f"time must be seconds in {TIME_RANGE_TEXT}"
        return Refusal(seq, 422, [problem(["time"], msg)])
    draft = state.get("draft")
    if draft is not None and not isinstance(draft, bool):
        return Refusal(seq, 422, [problem(["draft"], "draft must be true or false")])
    # Shadertoy's iMouse and iFrame (u_mouse, u_frame): pixels over the preview, frame count.
    mouse = state.get("mouse")
    if mouse is None:
        mouse = [0.0, 0.0, 0.0, 0.0]
    if (
        not isinstance(mouse, list)
        or len(mouse) != 4
        or not all(_is_number(m) and abs(m) <= 1e6 for m in mouse)
    ):
        msg = "mouse must be [x, y, click x, click y], pixels within ±1e6"
        return Refusal(seq, 422, [problem(["mouse"], msg)])
    frame = state.get("frame")
    if frame is None:
        frame = 0
    if not _is_int(frame) or not 0 <= frame <= 2**31 - 1:
        return Refusal(seq, 422, [problem(["frame"], "frame must be an integer ≥ 0")])
    body = state.get("preset")
    try:
        preset = Preset.model_validate({} if body is None else body)
        check_renderable(preset, target, settings)
    except ValidationError as exc:
        errors = clean_errors(list(exc.errors()))
        return Refusal(seq, 422, [{**e, "loc": ["preset", *e["loc"]]} for e in errors])
    except Unrenderable as exc:
        return Refusal(seq, exc.status, exc.errors)
    # A draft (asked for while the user drags): the same state without multisampling, two
    # to three times faster on llvmpipe; the page asks for the full frame on release.
    draft = draft is True and preset.samples > 1
    if draft:
        preset = preset.model_copy(update={"samples": 1})
    return Prepared(
        preset=preset,
        target=target,
        time=float(time),
        mouse=(float(mouse[0]), float(mouse[1]), float(mouse[2]), float(mouse[3])),
        frame=frame,
        seq=seq,
        state=state,
        draft=draft,
    )


def parse_message(text: str) -> Any:
    """json.loads, refusing what JSON.stringify never sends and Python would choke on later:
    NaN and Infinity, numbers out of a double's range, integers past Python's digit limit.
    Raises ValueError (JSONDecodeError is one) or RecursionError."""
    return json.loads(
        text, parse_int=_parse_int, parse_float=_parse_float, parse_constant=_parse_constant
    )


def _parse_int(text: str) -> int:
    limit = sys.get_int_max_str_digits() or 4300  # 0: no limit set; keep the default's
    if len(text) - text.startswith("-") > limit:
        raise ValueError(f"a number has more than {limit} digits")
    return int(text)


def _parse_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"the number {text[:QUOTE_CHARS]} is out of range")
    return value


def _parse_constant(text: str) -> float:
    raise ValueError(f"{text} is not a JSON number")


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
        self.taken: Prepared | Refusal | None = None  # what the current turn took, checked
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
                message = parse_message(text)
            except RecursionError:  # [[[[…]]]]
                await self._error(None, 400, "message is not JSON: nested too deeply")
                continue
            except ValueError as exc:  # JSONDecodeError, or a number parse_message refuses
                await self._error(None, 400, f"message is not JSON: {exc}")
                continue
            if not isinstance(message, dict):
                await self._error(
                    None,
                    400,
                    f"a message is a JSON object with a 'type', not {_kind_of(message)}",
                )
                continue
            kind = message.get("type")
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
                seq = message.get("seq")
                await self._error(
                    seq if _is_int(seq) else None,
                    400,
                    f"unknown message type {_quote(kind)}; send 'state' or 'ack'",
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
            self.taken = None
            try:
                result = await self._render()
            except Exception as exc:  # a bug must not end this session's renders silently
                seq = None if self.taken is None else self.taken.seq
                log.exception("stream: state %s failed", seq)
                await self._error(seq, 500, f"internal error: {exc!r}")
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

    def _take(self) -> Prepared | None:
        """Called when this stream's turn at the worker comes (not when it queued): the newest
        state, checked; None for nothing to render (a refused state is kept in `taken`)."""
        state, self.pending = self.pending, None
        if state is None:
            return None
        self.taken = prepare(state, self.settings)
        if isinstance(self.taken, Refusal):
            return None
        self.last_state = state
        return self.taken

    async def _render(self) -> tuple[dict[str, Any], bytes] | None:
        """(frame metadata, PNG) for the newest state, or None after sending the error it
        caused. The state is picked when the turn comes, so this stream never waits with more
        than one job, and never for a state that a newer one replaced meanwhile."""
        try:
            done = await self.service.render_newest(self._take)
        except WorkerError as exc:
            http = http_error(exc)
            await self._error(
                None if self.taken is None else self.taken.seq, http.status_code, http.detail
            )
            return None
        if isinstance(self.taken, Refusal):
            await self._error(self.taken.seq, self.taken.status, self.taken.detail)
        if done is None:
            return None
        prepared, reply = done
        meta = {
            "type": "frame",
            "seq": prepared.seq,
            "render_ms": round(reply["render_ms"], 2),
            "encode_ms": round(reply["encode_ms"], 2),
            "readback_ms": round(reply.get("readback_ms", 0.0), 2),  # of render_ms
            "worker_ms": round(reply.get("job_ms", 0.0), 2),  # the job in the worker
            "roundtrip_ms": round(reply.get("roundtrip_ms", 0.0), 2),  # the job, pipe included
            "built": reply["built"],
            "passes": reply.get("passes", []),  # [{name, ms}]: GPU time of each pass
            "width": reply["width"],
            "height": reply["height"],
            "target": prepared.target,
            "time": prepared.time,
            "draft": prepared.draft,
            "bytes": len(reply["png"]),
            # What the target's texels hold (8-bit, float16, float32): the page offers EXR.
            "precision": reply.get("precision"),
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


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _kind_of(value: Any) -> str:
    """A JSON value's kind, for an error message (never its repr: it may be huge or deep)."""
    names = {dict: "an object", list: "an array", str: "a string", bool: "a boolean"}
    if value is None:
        return "null"
    return names.get(type(value), "a number")


def _quote(value: Any) -> str:
    if isinstance(value, str):
        return repr(value[:QUOTE_CHARS] + ("…" if len(value) > QUOTE_CHARS else ""))
    return f"({_kind_of(value)})"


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
