"""POST /api/render: an inline preset in, a PNG out."""

from __future__ import annotations

import json
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Query, Response

from ...config import Settings
from ...pipeline import TARGET_DESCRIPTIONS, available_targets
from ...preset import Preset
from ...worker.protocol import WorkerError
from ..deps import JsonDep, ServiceDep, SettingsDep
from ..errors import JSON_BODY_CODES, WORKER_CODES, error_responses, http_error

router = APIRouter(prefix="/api", tags=["render"])

# The longest file name the OS takes (NAME_MAX): a longer one can name no file.
MAX_FILE_NAME_BYTES = 255

PNG_RESPONSES: dict[int | str, dict[str, Any]] = {
    200: {
        "content": {"image/png": {"schema": {"type": "string", "format": "binary"}}},
        "description": "The rendered image",
    },
    **error_responses(*WORKER_CODES),
}


def _problem(loc: list[str | int], msg: str) -> dict[str, Any]:
    return {"loc": loc, "msg": msg, "type": "value_error"}


def check_renderable(preset: Preset, target: str, settings: Settings) -> None:
    """Limits the model cannot know (server settings, the OS) and the target name.

    Raises a 422 whose detail is a list of validation errors: the HTTP handler wraps it in the
    one error shape, the stream sends it as it is."""
    if max(preset.size) > settings.max_size:
        msg = f"width and height must be at most {settings.max_size} (TOONLAB_MAX_SIZE)"
        raise HTTPException(422, [_problem(["body", "size"], msg)])
    kind, _, name = preset.scene.mesh.source.partition(":")
    if kind == "file" and len(name.encode()) > MAX_FILE_NAME_BYTES:
        msg = f"a mesh file name is at most {MAX_FILE_NAME_BYTES} bytes long"
        raise HTTPException(422, [_problem(["body", "scene", "mesh", "source"], msg)])
    known = available_targets(preset)
    if target not in known:
        msg = f"unknown target {target!r}; this preset has: {', '.join(known)}"
        raise HTTPException(422, [_problem(["query", "target"], msg)])


def png_response(reply: dict[str, Any]) -> Response:
    return Response(
        reply["png"],
        media_type="image/png",
        headers={
            "X-Render-Ms": f"{reply['render_ms']:.2f}",
            "X-Encode-Ms": f"{reply['encode_ms']:.2f}",
            "X-Roundtrip-Ms": f"{reply.get('roundtrip_ms', 0.0):.2f}",
            "X-Built": json.dumps(reply["built"], separators=(",", ":")),
            "Cache-Control": "no-store",
        },
    )


@router.post(
    "/render",
    response_class=Response,
    responses={**PNG_RESPONSES, **error_responses(*JSON_BODY_CODES)},
    dependencies=[JsonDep],
)
async def render(
    preset: Preset,
    service: ServiceDep,
    settings: SettingsDep,
    target: Annotated[
        str,
        Query(
            description="Render target to return: "
            + "; ".join(f"{k}: {v}" for k, v in TARGET_DESCRIPTIONS.items())
        ),
    ] = "final",
    time: Annotated[float, Query(ge=0.0, le=1e6, description="Seconds, for animation")] = 0.0,
) -> Response:
    """Render an inline preset (the body) and answer the PNG."""
    check_renderable(preset, target, settings)
    try:
        reply = await service.render(preset, target, time)
    except WorkerError as exc:
        raise http_error(exc) from None
    return png_response(reply)
