"""Meshes: the built-ins, files in the meshes folder, and uploads (parsed in the worker)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

from fastapi import Query, Request
from pydantic import ValidationError

from ...preset import MeshSpec, clean_errors
from ...render.meshes.catalog import (
    BUILTIN_NAMES,
    MESH_SUFFIXES,
    OTHER_MESH_FORMATS,
    other_format_message,
)
from ...worker.protocol import WorkerError
from ..deps import ServiceDep, SettingsDep, TokenDep
from ..errors import UPLOAD_CODES, WORKER_CODES, api_error, error_responses, http_error
from ..uploads import content_name, read_body, store, upload_suffix
from .table import RouteTable

router = RouteTable(prefix="/api/meshes", tags=["meshes"])


def preset_errors(exc: ValidationError, prefix: tuple[str, ...]) -> list[dict[str, Any]]:
    """A MeshSpec's errors located at the query parameter that carried the field."""
    return [{**e, "loc": [*prefix, *e["loc"]]} for e in clean_errors(list(exc.errors()))]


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
        "builtin": [f"builtin:{name}" for name in BUILTIN_NAMES],
        "files": [f"file:{name}" for name in files_with(settings.meshes_dir, MESH_SUFFIXES)],
        "uploads": [f"upload:{n}" for n in files_with(settings.uploads_dir, MESH_SUFFIXES)],
        "formats": list(MESH_SUFFIXES),
    }


@router.get("/edges", responses=error_responses(*WORKER_CODES))
async def mesh_edges(
    service: ServiceDep,
    source: Annotated[str, Query(description="A mesh source, as in a preset's scene.mesh")],
    detail: Annotated[int | None, Query(ge=1, le=512, description="Built-in detail")] = None,
    crease_angle: Annotated[
        float,
        Query(
            gt=0.0,
            lt=180.0,
            description="Crease where the angle between the two face normals exceeds this "
            "(degrees; n1·n2 < cos θ), not the dihedral angle",
        ),
    ] = 60.0,
) -> dict[str, Any]:
    """The edge classes preprocessing finds on the welded mesh: border (one face), crease,
    material (two materials meet), non-manifold (three or more faces), degenerate (no usable
    normal), and all edges ("edges"). Silhouettes depend on the view: found at render time."""
    try:
        spec = MeshSpec.model_validate({"source": source, "detail": detail})
    except ValidationError as exc:
        raise api_error(
            422, "validation", "the mesh is invalid", preset_errors(exc, ("query",))
        ) from None
    job = {"op": "mesh_edges", "mesh": spec.model_dump(mode="json"), "crease_angle": crease_angle}
    try:
        reply = await service.call(job)
    except WorkerError as exc:
        raise http_error(exc) from None
    reply.pop("ok", None)
    return reply


@router.post("", status_code=201, dependencies=[TokenDep], responses=error_responses(*UPLOAD_CODES))
async def upload_mesh(
    request: Request,
    service: ServiceDep,
    settings: SettingsDep,
    filename: Annotated[str, Query(description="Original file name; its suffix picks the format")],
) -> dict[str, Any]:
    """Upload a mesh file as the raw request body (application/octet-stream). The answer says
    what was read: triangles, vertices, materials, the glTF extensions decoded and ignored, and
    the bounding box as the file places it (before normalising to the unit sphere)."""
    given = filename.rsplit(".", 1)[-1].lower()
    if given in OTHER_MESH_FORMATS:
        what = f"unsupported format {given!r}: this is {OTHER_MESH_FORMATS[given]}"
        raise api_error(422, "format", other_format_message(what))
    suffix = upload_suffix(filename, MESH_SUFFIXES)
    data = await read_body(request, settings.max_upload_bytes)
    try:
        info = await service.call({"op": "inspect_mesh", "data": data, "suffix": suffix})
    except WorkerError as exc:
        raise http_error(exc) from None
    name = content_name(data, suffix)
    store(settings.uploads_dir, name, data, filename)
    return {
        "source": f"upload:{name}",
        "filename": filename,
        "bytes": len(data),
        "triangles": info["triangles"],
        "vertices": info["vertices"],
        "materials": info["materials"],
        "extensions": info["extensions"],
        "bounds": info["bounds"],
    }
