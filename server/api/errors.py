"""One error shape for every 4xx and 5xx answer, its OpenAPI models, and the handlers that give it.

Every error body is ``{"detail": {"error": KIND, "message": TEXT, "errors": [...]}}`` (``errors``
only where there is a list of problems: validation errors with ``loc``/``msg``/``type``, shader
diagnostics with ``file``/``line``/``message``). Worker failures become answers a person can act
on, and no body carries a path of the server's machine (paths relative to the configured folders).
"""

from __future__ import annotations

import errno
import logging
from collections.abc import Iterable
from http import HTTPStatus
from pathlib import Path
from typing import Any

from fastapi import FastAPI, HTTPException, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel, ConfigDict, Field
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import BaseRoute, Route

from ..failures import INTERNAL_MESSAGE, Failure, Unrenderable, scrub, worker_failure
from ..preset import clean_errors, error_summary
from ..worker.protocol import WorkerError
from .disconnect import CLIENT_GONE_STATUS, ClientGone

log = logging.getLogger("toonlab.api")


class ErrorItem(BaseModel):
    """One problem: a validation error (loc, msg, type) or a shader diagnostic (file, line...)."""

    model_config = ConfigDict(extra="allow")

    loc: list[str | int] | None = Field(None, description="JSON path of the field in the request")
    msg: str | None = None
    type: str | None = None
    file: str | None = Field(None, description="Shader file, relative to the shaders folder")
    line: int | None = None
    stage: str | None = None
    message: str | None = None
    severity: str | None = None


class ErrorDetail(BaseModel):
    error: str = Field(description="What kind of error, e.g. validation, not_found, shader")
    message: str = Field(description="One line for a person")
    errors: list[ErrorItem] | None = Field(None, description="Each problem, where there are many")


class ErrorBody(BaseModel):
    """The body of every 4xx and 5xx answer."""

    detail: ErrorDetail


ERROR_DESCRIPTIONS = {
    400: "The request cannot be read (e.g. a body that is not UTF-8)",
    403: "Missing or wrong X-Toonlab-Token header",
    404: "No such resource",
    409: "The file on disk is broken or cannot be read or written",
    413: "The body is larger than the limit (TOONLAB_MAX_JSON_BYTES or the upload limit)",
    415: "Wrong Content-Type",
    422: "Invalid input; `errors` names each field",
    500: "An unexpected server error (a bug; the log has the details)",
    502: "The render worker crashed; it was replaced",
    503: "The render service is busy or starting; try again shortly",
    504: "The render ran past the deadline; the worker was replaced",
    507: "The server's disk is full: a file could not be written (nothing was left behind)",
}

# What the render worker can answer, on every route that calls it.
WORKER_CODES = (422, 502, 503, 504)
# A JSON body: unreadable, too large, wrong type, invalid.
JSON_BODY_CODES = (400, 413, 415, 422)
# A file written in the server's folders: one that cannot be (409), a full disk (507).
WRITE_CODES = (409, 507)
UPLOAD_CODES = (403, 413, 415, 422, *WORKER_CODES, *WRITE_CODES)


def error_responses(*codes: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` for the error statuses an operation gives, each with ErrorBody."""
    return {
        code: {"model": ErrorBody, "description": ERROR_DESCRIPTIONS[code]}
        for code in sorted(set(codes))
    }


def api_error(
    status: int, kind: str, message: str, errors: list[dict[str, Any]] | None = None
) -> HTTPException:
    detail: dict[str, Any] = {"error": kind, "message": message}
    if errors is not None:
        detail["errors"] = errors
    return HTTPException(status, detail)


def field_error(
    status: int, loc: list[str | int], msg: str, kind: str = "validation"
) -> HTTPException:
    """A 4xx naming one field, in the shape of a validation error."""
    where = ".".join(str(p) for p in loc)
    return api_error(status, kind, f"{where}: {msg}", [{"loc": loc, "msg": msg, "type": kind}])


# What a write fails with when the disk (or the user's quota) has no room left.
DISK_FULL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT})


def write_error(what: str, exc: OSError) -> HTTPException:
    """A file the server could not write, naming it and why: 507 Insufficient Storage when
    the disk is full, 409 when the OS refuses it otherwise (no permission, a folder in the
    way, a read-only filesystem)."""
    message = f"{what} cannot be written: {exc.strerror or exc}"
    if exc.errno in DISK_FULL_ERRNOS:
        return api_error(507, "insufficient_storage", message)
    return api_error(409, "unusable_file", message)


def http_error(exc: WorkerError) -> HTTPException:
    """A worker's error as an answer: the status and text from the one failure table."""
    return http_failure(worker_failure(exc))


def http_failure(failure: Failure) -> HTTPException:
    return api_error(failure.status, failure.kind, failure.message, failure.errors)


# -- the handlers ------------------------------------------------------------------------------


def _kind_for(status: int) -> str:
    try:
        return HTTPStatus(status).phrase.lower().replace(" ", "_").replace("-", "_")
    except ValueError:
        return "error"


def normalise(status: int, detail: Any) -> dict[str, Any]:
    """Any HTTPException detail in the one shape: a list of errors becomes ``errors``, a text
    becomes ``message``."""
    if isinstance(detail, dict) and "error" in detail and "message" in detail:
        return detail
    if isinstance(detail, list):
        return {"error": "validation", "message": error_summary(detail), "errors": detail}
    if detail is None or detail == "":
        detail = _kind_for(status).replace("_", " ")
    return {"error": _kind_for(status), "message": str(detail)}


def allowed_methods(request: Request, routes: Iterable[BaseRoute]) -> str:
    """Every method some route serves at this path. Starlette's Allow names only the first route
    that matches, and FastAPI makes one route per method (GET, PUT, DELETE /api/presets/{name})."""
    path = request.scope["path"]
    methods: set[str] = set()
    for route in routes:
        if isinstance(route, Route) and route.methods and route.path_regex.match(path):
            methods |= route.methods
    if not methods:
        methods = {"GET", "HEAD"}  # the static files, mounted at /
    order = ("GET", "HEAD", "POST", "PUT", "PATCH", "DELETE")
    return ", ".join(sorted(methods, key=lambda m: (order.index(m) if m in order else 99, m)))


def install_error_handlers(
    app: FastAPI, roots: Iterable[Path], routes: Iterable[BaseRoute]
) -> None:
    """``roots``: the configured folders (paths in answers are made relative to them);
    ``routes``: every HTTP route, for the Allow header of 405 and OPTIONS."""
    roots = tuple(roots)
    routes = tuple(routes)

    def body(status: int, detail: dict[str, Any], headers: dict[str, str] | None = None):
        content = {"detail": jsonable_encoder(scrub(detail, roots))}
        return JSONResponse(content, status_code=status, headers=headers)

    @app.exception_handler(StarletteHTTPException)
    async def http_exception(request: Request, exc: StarletteHTTPException) -> Response:
        headers = dict(exc.headers or {})
        if exc.status_code == 405:
            allow = allowed_methods(request, routes)
            if request.method == "OPTIONS":
                return Response(status_code=204, headers={"Allow": f"{allow}, OPTIONS"})
            headers["Allow"] = allow
        return body(exc.status_code, normalise(exc.status_code, exc.detail), headers or None)

    @app.exception_handler(RequestValidationError)
    async def validation_error(request: Request, exc: RequestValidationError) -> Response:
        # Drop the echoed input: a preset may carry whole shader files.
        errors = clean_errors(list(exc.errors()))
        return body(
            422, {"error": "validation", "message": error_summary(errors), "errors": errors}
        )

    @app.exception_handler(Unrenderable)
    async def unrenderable(request: Request, exc: Unrenderable) -> Response:
        # The domain's refusal (server/render_limits.py), in the shape of a validation error.
        errors = exc.errors
        return body(
            exc.status, {"error": exc.kind, "message": error_summary(errors), "errors": errors}
        )

    @app.exception_handler(ClientGone)
    async def client_gone(request: Request, exc: ClientGone) -> Response:
        # Nobody reads this answer; the log says why the work stopped.
        log.info(
            "%s %s: the client went away; its work was stopped", request.method, request.url.path
        )
        return Response(status_code=CLIENT_GONE_STATUS)

    @app.exception_handler(Exception)
    async def unexpected(request: Request, exc: Exception) -> Response:
        # The safety net: a bug is logged with its traceback and answered without internals.
        log.exception("unexpected error on %s %s", request.method, request.url.path)
        return body(500, {"error": "internal", "message": INTERNAL_MESSAGE})
