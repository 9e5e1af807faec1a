"""GET /: the page, with this server's token written into it (the rest of web/ is static)."""

from __future__ import annotations

from fastapi import Request
from fastapi.responses import HTMLResponse

from .table import RouteTable

router = RouteTable()

TOKEN_PLACEHOLDER = "{{TOONLAB_TOKEN}}"


@router.get("/", include_in_schema=False)
async def index(request: Request) -> HTMLResponse:
    state = request.app.state
    page = (state.settings.web_dir / "index.html").read_text(encoding="utf-8")
    return HTMLResponse(
        page.replace(TOKEN_PLACEHOLDER, state.token), headers={"Cache-Control": "no-store"}
    )
