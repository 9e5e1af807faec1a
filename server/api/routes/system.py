"""Health, GL capabilities, techniques and the preset schema."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import Path

from ... import techniques
from ...preset import Preset
from ...targets import TARGET_DESCRIPTIONS
from ...worker.protocol import WorkerError
from ..deps import ServiceDep
from ..errors import api_error, error_responses, http_error
from .table import RouteTable

router = RouteTable(tags=["system"])

TechniqueName = Annotated[
    str, Path(description="A technique's name, e.g. cel", pattern=r"^[a-z][a-z0-9_]{0,63}$")
]


@router.get("/healthz")
async def healthz(service: ServiceDep) -> dict[str, Any]:
    pool = service.pool
    return {"status": "ok", "worker_pid": pool.active_pid, "replacements": pool.replacements}


@router.get("/api/gl", responses=error_responses(502, 503, 504))
async def gl(service: ServiceDep) -> dict[str, Any]:
    """Renderer, version and the limits the techniques depend on, from the render worker."""
    try:
        return await service.gl_info()
    except WorkerError as exc:
        raise http_error(exc) from None


@router.get("/api/techniques")
async def list_techniques() -> dict[str, Any]:
    return {
        "techniques": [t.describe() for t in techniques.REGISTRY.values()],
        "targets": TARGET_DESCRIPTIONS,
    }


@router.get("/api/techniques/{name}", responses=error_responses(404, 422))
async def get_technique(name: TechniqueName) -> dict[str, Any]:
    try:
        return techniques.get(name).describe()
    except KeyError as exc:
        raise api_error(404, "not_found", str(exc.args[0])) from None


@router.get("/api/schema")
async def preset_schema() -> dict[str, Any]:
    """The JSON Schema of a preset (every technique's parameters included)."""
    return Preset.model_json_schema()
