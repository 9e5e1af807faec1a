"""Read-only access to the GLSL files, for the page's editor tabs."""

from __future__ import annotations

import errno
from typing import Annotated, Any

from fastapi import Path, Response
from fastapi.responses import PlainTextResponse

from ...render.shader_source import SHADER_PATH_RE, check_shader_path
from ..deps import SettingsDep, anchored_pattern
from ..errors import api_error, error_responses, field_error
from .table import RouteTable

router = RouteTable(prefix="/api/shaders", tags=["shaders"])
STAGE_SUFFIXES = (".vert", ".frag", ".geom")
# The OS's limits (NAME_MAX, and well under PATH_MAX): longer paths can name no file.
MAX_PART_BYTES = 255
MAX_PATH_BYTES = 1024
LOC = ["path", "path"]

ShaderPathParam = Annotated[
    str,
    Path(
        description="A file under shaders/, e.g. cel/cel.frag or lib/scene.glsl",
        pattern=anchored_pattern(SHADER_PATH_RE),
        max_length=MAX_PATH_BYTES,
    ),
]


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


@router.get(
    "/{path:path}",
    # Response, not PlainTextResponse: the error answers are JSON, documented as such.
    response_class=Response,
    responses={
        200: {
            "content": {"text/plain": {"schema": {"type": "string"}}},
            "description": "The file's text",
        },
        **error_responses(404, 409, 422),
    },
)
async def get_shader(path: ShaderPathParam, settings: SettingsDep) -> PlainTextResponse:
    try:
        rel = check_shader_path(path)
    except ValueError as exc:
        raise field_error(422, LOC, str(exc)) from None
    if len(rel.encode()) > MAX_PATH_BYTES or any(
        len(part.encode()) > MAX_PART_BYTES for part in rel.split("/")
    ):
        msg = f"a shader path is at most {MAX_PATH_BYTES} bytes, each part {MAX_PART_BYTES}"
        raise field_error(422, LOC, msg)
    file = settings.shaders_dir / rel
    try:
        if not file.is_file():
            raise api_error(404, "not_found", f"no shader file {rel!r}")
        text = file.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise api_error(409, "broken_file", f"shader file {rel!r} is not UTF-8 text") from None
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            raise field_error(422, LOC, "the path is too long for this system") from None
        msg = f"shader file {rel!r} cannot be read: {exc.strerror}"
        raise api_error(409, "unreadable_file", msg) from None
    return PlainTextResponse(text, headers={"Cache-Control": "no-store"})
