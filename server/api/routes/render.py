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
from ..errors import http_error

router = APIRouter(prefix="/api", tags=["render"])

PNG_RESPONSES: dict[int | str, dict[str, Any]] = {
    200: {"content": {"image/png": {}}, "description": "The rendered image"},
    422: {"description": "Invalid preset, shader compile/link errors, unknown target"},
    504: {"description": "The render ran past the deadline; the worker was replaced"},
}


def check_renderable(preset: Preset, target: str, settings: Settings) -> None:
    """Limits the model cannot know (server settings) and the target name."""
    if max(preset.size) > settings.max_size:
        raise HTTPException(
            422,
            [
                {
                    "loc": ["body", "size"],
                    "msg": f"width and height must be at most "
                    f"{settings.max_size} (TOONLAB_MAX_SIZE)",
                    "type": "value_error",
                }
            ],
        )
    known = available_targets(preset)
    if target not in known:
        raise HTTPException(
            422,
            [
                {
                    "loc": ["query", "target"],
                    "msg": f"unknown target {target!r}; this preset has: {', '.join(known)}",
                    "type": "value_error",
                }
            ],
        )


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


@router.post("/render", response_class=Response, responses=PNG_RESPONSES, dependencies=[JsonDep])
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
