"""A module's routes, declared as on an APIRouter and added to the app once (``add_to``).

An APIRouter analyses each endpoint (its signature, dependencies, a pydantic TypeAdapter per
parameter and response) when it is decorated, and FastAPI does it all again for the app's copy
when the router is included: at ``include_router`` in older releases, at the first request
since 0.16x (35 ms of the first request here, on the way to the first frame). A table only
records what was declared; ``add_to`` hands each route to the app's own router, so each is
analysed once, with the app's dependency overrides, exactly as ``@app.get`` would make it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from fastapi import FastAPI
from starlette.routing import BaseRoute

Endpoint = Callable[..., Any]


class RouteTable:
    def __init__(self, prefix: str = "", tags: list[str] | None = None) -> None:
        self.prefix = prefix
        self.tags = list(tags or [])
        self._http: list[tuple[str, Endpoint, dict[str, Any]]] = []
        self._websockets: list[tuple[str, Endpoint, dict[str, Any]]] = []

    def add_api_route(self, path: str, endpoint: Endpoint, **options: Any) -> None:
        options["tags"] = [*self.tags, *options.get("tags", ())]
        self._http.append((self.prefix + path, endpoint, options))

    def api_route(self, path: str, **options: Any) -> Callable[[Endpoint], Endpoint]:
        def declare(endpoint: Endpoint) -> Endpoint:
            self.add_api_route(path, endpoint, **options)
            return endpoint

        return declare

    def get(self, path: str, **options: Any) -> Callable[[Endpoint], Endpoint]:
        return self.api_route(path, methods=["GET"], **options)

    def post(self, path: str, **options: Any) -> Callable[[Endpoint], Endpoint]:
        return self.api_route(path, methods=["POST"], **options)

    def put(self, path: str, **options: Any) -> Callable[[Endpoint], Endpoint]:
        return self.api_route(path, methods=["PUT"], **options)

    def delete(self, path: str, **options: Any) -> Callable[[Endpoint], Endpoint]:
        return self.api_route(path, methods=["DELETE"], **options)

    def websocket(self, path: str, **options: Any) -> Callable[[Endpoint], Endpoint]:
        def declare(endpoint: Endpoint) -> Endpoint:
            self._websockets.append((self.prefix + path, endpoint, options))
            return endpoint

        return declare

    def add_to(self, app: FastAPI) -> list[BaseRoute]:
        """Make the routes on ``app`` (in the order declared); the routes made."""
        before = len(app.router.routes)
        for path, endpoint, options in self._http:
            app.router.add_api_route(path, endpoint, **options)
        for path, endpoint, options in self._websockets:
            app.router.add_api_websocket_route(path, endpoint, **options)
        return app.router.routes[before:]
