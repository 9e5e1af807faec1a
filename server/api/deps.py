"""Dependencies shared by the routers, as Annotated aliases.

Each is ``async def`` though none awaits: FastAPI runs a plain ``def`` dependency in its thread
pool, a hand-over to a thread and back per dependency per request (three for a render: a
third of the serving cost measured in bench/README.md), for work of a few
attribute reads.
"""

from __future__ import annotations

import re
from typing import Annotated

from fastapi import Depends, Header, HTTPException, Request

from ..config import Settings
from ..preset_store import PresetStore
from .render_service import RenderService
from .security import tokens_match


async def _settings(request: Request) -> Settings:
    return request.app.state.settings


async def _service(request: Request) -> RenderService:
    return request.app.state.render


async def _store(request: Request) -> PresetStore:
    return request.app.state.store


async def require_token(
    request: Request, x_toonlab_token: Annotated[str | None, Header()] = None
) -> None:
    """Every request that changes something carries the per-launch token."""
    if not tokens_match(x_toonlab_token, request.app.state.token):
        raise HTTPException(
            403, {"error": "token", "message": "missing or wrong X-Toonlab-Token header"}
        )


def sends_json(request: Request) -> bool:
    return request.headers.get("content-type", "").split(";")[0].strip().lower() == (
        "application/json"
    )


async def require_json(request: Request) -> None:
    """JSON bodies only: a cross-site form cannot send one without a CORS preflight."""
    if not sends_json(request):
        raise HTTPException(415, {"error": "content_type", "message": "send application/json"})


def anchored_pattern(rx: re.Pattern[str]) -> str:
    """A Python name pattern as OpenAPI (and pydantic) take it: ``^...$``, where ``$`` means the
    very end (Python's ``\\Z``), so the documented pattern is the one that is checked."""
    body = rx.pattern.removeprefix(r"\A").removeprefix("^")
    body = body.removesuffix(r"\Z").removesuffix(r"\z").removesuffix("$")
    return f"^{body}$"


SettingsDep = Annotated[Settings, Depends(_settings)]
ServiceDep = Annotated[RenderService, Depends(_service)]
StoreDep = Annotated[PresetStore, Depends(_store)]
TokenDep = Depends(require_token)
JsonDep = Depends(require_json)
