"""Read-only access to the GLSL files, for the page's editor tabs."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException
from fastapi.responses import PlainTextResponse

from ...render.shader_source import SHADER_PATH_RE, check_shader_path
from ..deps import SettingsDep

router = APIRouter(prefix="/api/shaders", tags=["shaders"])
STAGE_SUFFIXES = (".vert", ".frag", ".geom")


@router.get("")
async def list_shaders(settings: SettingsDep) -> dict[str, Any]:
    root = settings.shaders_dir
    files = []
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root).as_posix()
        if path.is_file() and SHADER_PATH_RE.match(rel):
            kind = "stage" if path.suffix in STAGE_SUFFIXES else "include"
            files.append({"path": rel, "kind": kind})
    return {"files": files}


@router.get("/{path:path}", response_class=PlainTextResponse)
async def get_shader(path: str, settings: SettingsDep) -> PlainTextResponse:
    try:
        rel = check_shader_path(path)
    except ValueError as exc:
        raise HTTPException(422, {"error": "path", "message": str(exc)}) from None
    file = settings.shaders_dir / rel
    if not file.is_file():
        raise HTTPException(404, {"error": "not_found", "message": f"no shader file {rel!r}"})
    return PlainTextResponse(
        file.read_text(encoding="utf-8"), headers={"Cache-Control": "no-store"}
    )
