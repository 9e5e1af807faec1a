"""User images (X-toon tone maps): those in the textures folder, and uploads checked in the
worker (the PNG decoder runs where a hostile file can be killed)."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import Query, Request

from ...render.image_refs import MAX_IMAGE_BYTES
from ...worker.protocol import InspectImageJob, Op, WorkerError
from ..deps import ServiceDep, SettingsDep, TokenDep
from ..errors import UPLOAD_CODES, error_responses, http_error
from ..uploads import content_name, read_body, store, upload_suffix
from .meshes import files_with
from .table import RouteTable

router = RouteTable(prefix="/api/images", tags=["images"])


@router.get("")
async def list_images(settings: SettingsDep) -> dict[str, Any]:
    return {
        "files": [f"file:{n}" for n in files_with(settings.textures_dir, ("png",))],
        "uploads": [f"upload:{n}" for n in files_with(settings.uploads_dir, ("png",))],
    }


@router.post("", status_code=201, dependencies=[TokenDep], responses=error_responses(*UPLOAD_CODES))
async def upload_image(
    request: Request,
    service: ServiceDep,
    settings: SettingsDep,
    filename: Annotated[str, Query(description="Original file name, a .png")],
) -> dict[str, Any]:
    """Upload a PNG (e.g. an X-toon tone map) as the raw body; answers its reference."""
    suffix = upload_suffix(filename, ("png",))
    data = await read_body(request, MAX_IMAGE_BYTES)
    name = content_name(data, suffix)
    # The worker reads images from the uploads folder, so the file is stored first and
    # removed again if it is not a usable PNG (unless an earlier upload had stored it).
    existed = (settings.uploads_dir / name).exists()
    path = store(settings.uploads_dir, name, data, filename)
    try:
        info = await service.call(InspectImageJob(op=Op.INSPECT_IMAGE, ref=f"upload:{name}"))
    except WorkerError as exc:
        if not existed:
            path.unlink(missing_ok=True)
        raise http_error(exc) from None
    return {"image": f"upload:{name}", "filename": filename, "bytes": len(data), **info}
