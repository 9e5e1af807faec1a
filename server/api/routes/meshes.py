"""Meshes: the built-ins, files in the meshes folder, and uploads (parsed in the worker)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

from fastapi import APIRouter, Query, Request

from ...render.meshes.builtin import BUILTIN_MESHES
from ...render.meshes.loader import MESH_SUFFIXES
from ...worker.protocol import WorkerError
from ..deps import ServiceDep, SettingsDep, TokenDep
from ..errors import UPLOAD_CODES, error_responses, http_error
from ..uploads import content_name, read_body, store, upload_suffix

router = APIRouter(prefix="/api/meshes", tags=["meshes"])


def files_with(folder: Path, suffixes: tuple[str, ...]) -> list[str]:
    """Names of the files in ``folder`` with one of ``suffixes`` (no dot files)."""
    if not folder.is_dir():
        return []
    return sorted(
        p.name
        for p in folder.iterdir()
        if p.is_file() and not p.name.startswith(".") and p.suffix.lower().lstrip(".") in suffixes
    )


@router.get("")
async def list_meshes(settings: SettingsDep) -> dict[str, Any]:
    return {
        "builtin": [f"builtin:{name}" for name in BUILTIN_MESHES],
        "files": [f"file:{name}" for name in files_with(settings.meshes_dir, MESH_SUFFIXES)],
        "uploads": [f"upload:{n}" for n in files_with(settings.uploads_dir, MESH_SUFFIXES)],
        "formats": list(MESH_SUFFIXES),
    }


@router.post("", status_code=201, dependencies=[TokenDep], responses=error_responses(*UPLOAD_CODES))
async def upload_mesh(
    request: Request,
    service: ServiceDep,
    settings: SettingsDep,
    filename: Annotated[str, Query(description="Original file name; its suffix picks the format")],
) -> dict[str, Any]:
    """Upload a mesh file as the raw request body (application/octet-stream)."""
    suffix = upload_suffix(filename, MESH_SUFFIXES)
    data = await read_body(request, settings.max_upload_bytes)
    try:
        info = await service.call({"op": "inspect_mesh", "data": data, "suffix": suffix})
    except WorkerError as exc:
        raise http_error(exc) from None
    name = content_name(data, suffix)
    store(settings.uploads_dir, name, data)
    return {
        "source": f"upload:{name}",
        "filename": filename,
        "bytes": len(data),
        "triangles": info["triangles"],
        "vertices": info["vertices"],
        "materials": info["materials"],
    }
