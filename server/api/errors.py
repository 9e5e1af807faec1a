"""Worker failures as HTTP answers a person can act on (never a bare 500 for user input)."""

from __future__ import annotations

from fastapi import HTTPException

from ..worker.protocol import WorkerCrashed, WorkerError, WorkerTimeout

STATUS_BY_KIND = {
    "shader": 422,
    "preset": 422,
    "mesh": 422,
    "target": 422,
    "uniform": 422,
    "image": 422,
    "busy": 503,
    "closed": 503,
    "startup": 503,
}

MESSAGES = {
    "shader": "the shader did not compile or link",
    "preset": "the preset is invalid",
    "mesh": "the mesh cannot be used",
    "target": "unknown render target",
    "image": "a user image cannot be used",
}


def http_error(exc: WorkerError) -> HTTPException:
    if isinstance(exc, WorkerTimeout):
        return HTTPException(504, {"error": "timeout", "message": str(exc.detail)})
    if isinstance(exc, WorkerCrashed):
        return HTTPException(502, {"error": "worker_crashed", "message": str(exc.detail)})
    status = STATUS_BY_KIND.get(exc.kind, 500)
    detail: dict[str, object] = {"error": exc.kind}
    if isinstance(exc.detail, list):
        detail["message"] = MESSAGES.get(exc.kind, exc.kind)
        detail["errors"] = exc.detail
    else:
        detail["message"] = str(exc.detail)
    return HTTPException(status, detail)
