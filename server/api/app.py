"""The FastAPI application, assembled: its state, the routers (server/api/routes/), the error
handlers, the static page, the middleware and the worker lifecycle."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI
from fastapi.responses import Response
from fastapi.staticfiles import StaticFiles

from ..atomic import remove_stale_temps
from ..config import Settings, get_settings
from ..preset_store import PresetStore
from ..start_marks import mark
from ..worker.pool import WorkerPool, server_pool
from .body_limit import BodyLimit
from .errors import install_error_handlers
from .render_service import RenderService
from .routes import images, live, meshes, page, presets, render, shaders, sheet, system
from .security import HostAllowList, new_token
from .stream import StreamHub
from .watch import watch_folders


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
        mark("web: worker ready, serving")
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

    # Each route made once, on the app's own router (routes/table.py: not include_router).
    route_modules = (render, presets, meshes, images, shaders, system, sheet, live, page)
    routes = [route for module in route_modules for route in module.router.add_to(app)]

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
        routes=routes,
    )

    app.add_middleware(
        BodyLimit,
        max_json_bytes=settings.max_json_bytes,
        max_upload_bytes=settings.max_upload_bytes,
    )
    # Added last, so outermost: a foreign Host is refused before anything else runs.
    app.add_middleware(HostAllowList, allowed=settings.allowed_hosts)
    return app
