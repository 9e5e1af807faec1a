"""Meshes: the built-ins, files in the meshes folder, and uploads (parsed in the worker)."""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Query, Request

from ...render.meshes.builtin import BUILTIN_MESHES
from ...render.meshes.loader import MESH_SUFFIXES
from ...worker.protocol import WorkerError
from ..deps import ServiceDep, SettingsDep, TokenDep
from ..errors import http_error

router = APIRouter(prefix="/api/meshes", tags=["meshes"])
FILENAME_RE = re.compile(r"^[A-Za-z0-9_\-. ]{1,128}$")


def _mesh_files(folder: Any) -> list[str]:
    if not folder.is_dir():
        return []
    return sorted(
        p.name
        for p in folder.iterdir()
        if p.is_file() and p.suffix.lower().lstrip(".") in MESH_SUFFIXES
    )


@router.get("")
async def list_meshes(settings: SettingsDep) -> dict[str, Any]:
    return {
        "builtin": [f"builtin:{name}" for name in BUILTIN_MESHES],
        "files": [f"file:{name}" for name in _mesh_files(settings.meshes_dir)],
        "uploads": [f"upload:{name}" for name in _mesh_files(settings.uploads_dir)],
        "formats": list(MESH_SUFFIXES),
    }


@router.post("", status_code=201, dependencies=[TokenDep])
async def upload_mesh(
    request: Request,
    service: ServiceDep,
    settings: SettingsDep,
    filename: Annotated[str, Query(description="Original file name; its suffix picks the format")],
) -> dict[str, Any]:
    """Upload a mesh file as the raw request body (application/octet-stream)."""
    kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if kind != "application/octet-stream":
        raise HTTPException(
            415, {"error": "content_type", "message": "send the file as application/octet-stream"}
        )
    if not FILENAME_RE.match(filename) or "." not in filename:
        raise HTTPException(422, {"error": "filename", "message": "filename must be like part.obj"})
    suffix = filename.rsplit(".", 1)[1].lower()
    if suffix not in MESH_SUFFIXES:
        raise HTTPException(
            422,
            {
                "error": "format",
                "message": f"unsupported format {suffix!r}; use one of {', '.join(MESH_SUFFIXES)}",
            },
        )
    limit = settings.max_upload_bytes
    declared = request.headers.get("content-length")
    if declared and declared.isdigit() and int(declared) > limit:
        raise HTTPException(413, {"error": "too_large", "message": f"limit is {limit} bytes"})
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise HTTPException(413, {"error": "too_large", "message": f"limit is {limit} bytes"})
        chunks.append(chunk)
    data = b"".join(chunks)
    if not data:
        raise HTTPException(422, {"error": "empty", "message": "the body is empty"})
    try:
        info = await service.call({"op": "inspect_mesh", "data": data, "suffix": suffix})
    except WorkerError as exc:
        raise http_error(exc) from None
    digest = hashlib.sha256(data).hexdigest()[:32]
    name = f"{digest}.{suffix}"
    folder = settings.uploads_dir
    folder.mkdir(parents=True, exist_ok=True)
    if not (folder / name).exists():
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, folder / name)
    return {
        "source": f"upload:{name}",
        "filename": filename,
        "bytes": len(data),
        "triangles": info["triangles"],
        "vertices": info["vertices"],
        "materials": info["materials"],
    }
