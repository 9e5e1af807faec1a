"""The FastAPI application: routers, security middleware, static page, worker lifecycle."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI, WebSocket
from fastapi.responses import HTMLResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.routing import Route

from ..atomic import remove_stale_temps
from ..config import Settings, get_settings
from ..preset_store import PresetStore
from ..worker.pool import WorkerPool, server_pool
from .body_limit import BodyLimit
from .errors import install_error_handlers
from .render_service import RenderService
from .routes import images, meshes, presets, render, shaders, sheet, system
from .security import HostAllowList, new_token, origin_allowed, tokens_match
from .stream import StreamHub, StreamSession
from .watch import watch_folders

TOKEN_PLACEHOLDER = "{{TOONLAB_TOKEN}}"


class RevalidatedStaticFiles(StaticFiles):
    """The page's files with ``Cache-Control: no-cache``: the browser revalidates (ETag) on each
    load, so a pulled or edited module is never run stale beside fresh ones."""

    def file_response(self, *args: Any, **kwargs: Any) -> Response:
        response = super().file_response(*args, **kwargs)
        response.headers["Cache-Control"] = "no-cache"
        return response


def create_app(settings: Settings | None = None, pool: WorkerPool | None = None) -> FastAPI:
    settings = settings or get_settings()
    pool = pool or server_pool(settings)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        pool.launch()  # the warm-up render (toonlab serve launched it before its imports)
        await asyncio.to_thread(pool.start)
        stop = asyncio.Event()
        watcher = asyncio.create_task(
            watch_folders(app.state.hub, settings.shaders_dir, settings.presets_dir, stop)
        )
        try:
            yield
        finally:
            stop.set()
            await asyncio.wait({watcher}, timeout=2)
            watcher.cancel()
            await asyncio.to_thread(pool.close)

    app = FastAPI(
        title="toonlab",
        description="A shader playground for non-photorealistic rendering: render presets of "
        "cel, X-toon, TF2, Gooch and inking techniques through a REST API.",
        version="0.1.0",
        lifespan=lifespan,
    )
    app.state.settings = settings
    app.state.token = settings.token or new_token()
    app.state.render = RenderService(pool, settings.shaders_dir)
    app.state.store = PresetStore(settings.presets_dir)
    remove_stale_temps(settings.uploads_dir)  # an upload killed mid-write leaves a hidden temp
    app.state.hub = StreamHub()

    routers = (render, presets, meshes, images, shaders, system, sheet)
    for module in routers:
        app.include_router(module.router)

    @app.websocket("/api/stream")
    async def stream(ws: WebSocket, token: str | None = None) -> None:
        """Live preview: see server/api/stream.py for the protocol."""
        if not origin_allowed(ws.headers.get("origin"), ws.headers.get("host")):
            await ws.close(code=1008, reason="Origin must be this server")
            return
        if not tokens_match(token, app.state.token):
            await ws.close(code=1008, reason="missing or wrong token")
            return
        await ws.accept()
        session = StreamSession(ws, app.state.render, settings)
        app.state.hub.sessions.add(session)
        try:
            await session.run()
        finally:
            app.state.hub.sessions.discard(session)

    @app.get("/", include_in_schema=False)
    async def index() -> HTMLResponse:
        page = (settings.web_dir / "index.html").read_text(encoding="utf-8")
        return HTMLResponse(
            page.replace(TOKEN_PLACEHOLDER, app.state.token),
            headers={"Cache-Control": "no-store"},
        )

    if settings.web_dir.is_dir():
        app.mount("/", RevalidatedStaticFiles(directory=settings.web_dir), name="web")

    install_error_handlers(
        app,
        roots=(
            settings.shaders_dir,
            settings.presets_dir,
            settings.meshes_dir,
            settings.uploads_dir,
            settings.textures_dir,
            settings.web_dir,
        ),
        routes=[
            *(route for module in routers for route in module.router.routes),
            *(route for route in app.router.routes if isinstance(route, Route)),
        ],
    )

    app.add_middleware(
        BodyLimit,
        max_json_bytes=settings.max_json_bytes,
        max_upload_bytes=settings.max_upload_bytes,
    )
    # Added last, so outermost: a foreign Host is refused before anything else runs.
    app.add_middleware(HostAllowList, allowed=settings.allowed_hosts)
    return app
