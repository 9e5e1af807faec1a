"""POST /api/render: an inline preset in, a PNG out."""

from __future__ import annotations

import inspect
import json
import math
from collections.abc import Callable, Coroutine
from typing import Annotated, Any, Literal

from fastapi import HTTPException, Query, Request, Response
from fastapi.responses import JSONResponse
from fastapi.routing import APIRoute
from pydantic import BaseModel, ConfigDict
from starlette.types import Message

from ...failures import problem
from ...preset import Preset
from ...render.image_format_names import PNG16_TARGETS
from ...render_limits import MAX_TIME_S, check_renderable
from ...targets import TARGET_DESCRIPTIONS, frame_targets
from ...worker.protocol import WorkerError
from ..deps import JsonDep, ServiceDep, SettingsDep, sends_json
from ..disconnect import unless_disconnected
from ..errors import JSON_BODY_CODES, WORKER_CODES, error_responses, http_error
from .table import RouteTable

router = RouteTable(prefix="/api", tags=["render"])

PNG_RESPONSES: dict[int | str, dict[str, Any]] = {
    200: {
        "content": {"image/png": {"schema": {"type": "string", "format": "binary"}}},
        "description": "The rendered image",
    },
    **error_responses(*WORKER_CODES),
}


def json_numbers(value: Any) -> Any:
    """``value`` with every float JSON cannot hold written as a string: "inf", "-inf", "nan"
    (a float target can store them: a kernel of 1e308, a division by zero in a shader)."""
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, list):
        return [json_numbers(v) for v in value]
    if isinstance(value, dict):
        return {k: json_numbers(v) for k, v in value.items()}
    return value


@router.post(
    "/targets",
    responses=error_responses(*JSON_BODY_CODES),
    dependencies=[JsonDep],
)
async def targets(preset: Preset) -> dict[str, list[dict[str, str]]]:
    """Every render target this preset produces, in pipeline order, each with what it shows:
    the names ``?target=`` and the page's pass inspector take (server/targets.py names them;
    nothing is rendered)."""
    return {"targets": [{"name": t.name, "title": t.title} for t in frame_targets(preset)]}


def png_response(reply: dict[str, Any]) -> Response:
    return Response(
        reply["png"],
        media_type="image/png",
        headers={
            "X-Render-Ms": f"{reply['render_ms']:.2f}",
            "X-Encode-Ms": f"{reply['encode_ms']:.2f}",
            "X-Readback-Ms": f"{reply.get('readback_ms', 0.0):.2f}",  # of X-Render-Ms
            "X-Worker-Ms": f"{reply.get('job_ms', 0.0):.2f}",  # the job in the worker
            "X-Roundtrip-Ms": f"{reply.get('roundtrip_ms', 0.0):.2f}",
            "X-Built": json.dumps(reply["built"], separators=(",", ":")),
            # Each pass's GPU time (GL timer queries): [{"name": target, "ms": float|null}].
            "X-Pass-Ms": json.dumps(reply.get("passes", []), separators=(",", ":")),
            "Cache-Control": "no-store",
        },
    )


def image_response(reply: dict[str, Any]) -> Response:
    """An image file other than the 8-bit PNG (the worker's "image" job): the PNG answer's
    headers about the render, its own media type, and what the target's texels hold
    (X-Precision: 8-bit, float16 or float32)."""
    response = png_response({**reply, "png": reply["data"]})
    response.headers["content-type"] = reply["media_type"]
    response.headers["X-Precision"] = reply["precision"]
    return response


def vector_response(reply: dict[str, Any]) -> Response:
    return Response(
        reply["data"],
        media_type=reply["media_type"],
        headers={
            "X-Export-Ms": f"{reply['export_ms']:.2f}",
            "X-Roundtrip-Ms": f"{reply.get('roundtrip_ms', 0.0):.2f}",
            # Paths per group id: {"silhouette": 1, "crease": 2, "hidden-crease": 3, ...}.
            "X-Paths": json.dumps(reply["paths"], separators=(",", ":")),
            "Cache-Control": "no-store",
        },
    )


# The query parameters of POST /api/render, declared once: for FastAPI (the OpenAPI document,
# and the answers to bad values) and for the lean path's model below.
TargetQuery = Annotated[
    str,
    Query(
        description="Render target to return: "
        + "; ".join(f"{k}: {v}" for k, v in TARGET_DESCRIPTIONS.items())
    ),
]
TimeQuery = Annotated[float, Query(ge=0.0, le=MAX_TIME_S, description="Seconds, for animation")]
FormatQuery = Annotated[
    Literal["png", "json-probe", "svg", "pdf", "exr", "png16"],
    Query(
        description="png: the image; json-probe: the raw values of the target at (x, y); "
        "svg, pdf: the visible edges (explicit-edges classes) as vector strokes; "
        "exr: the target's stored values as OpenEXR (RGBA, half or float as the target "
        "holds them, linear, unclamped); png16: the G-buffer's normal (RGB) or depth (grey) "
        "as a 16-bit PNG"
    ),
]
XQuery = Annotated[int | None, Query(ge=0, description="json-probe: column from the left")]
YQuery = Annotated[int | None, Query(ge=0, description="json-probe: row from the top")]
HiddenQuery = Annotated[
    bool, Query(description="svg, pdf: also the hidden edges, as thin dashed strokes")
]
UnderlayQuery = Annotated[
    bool, Query(description="svg, pdf: the shaded image (the scene pass) under the strokes")
]


class RenderQuery(BaseModel):
    """The same parameters, validated in one call (other names are ignored, as FastAPI does)."""

    model_config = ConfigDict(extra="ignore")

    target: TargetQuery = "final"
    time: TimeQuery = 0.0
    format: FormatQuery = "png"
    x: XQuery = None
    y: YQuery = None
    hidden: HiddenQuery = False
    underlay: UnderlayQuery = False


class LeanRenderRoute(APIRoute):
    """POST /api/render with FastAPI's request handling short-cut when the request is good.

    FastAPI's generic handler (reading the body, solving three dependencies, validating the
    body and seven query parameters one by one) costs about half of the web process's time
    per frame (bench/README.md). For a request with a JSON content type, a JSON body
    that is a valid preset and valid query parameters, this route does the same with one
    validation call for the body and one for the query, then calls the endpoint with the
    values FastAPI would have given it. Anything else (another content type, no body, bad
    JSON, an invalid preset or parameter, dependency overrides) goes on to FastAPI's handler
    as before, the body already read, so every error answer is FastAPI's own."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        full = super().get_route_handler()
        endpoint = self.endpoint

        async def handler(request: Request) -> Response:
            if not lean_candidate(request):
                return await full(request)
            try:
                body = await request.body()
            except HTTPException:  # the body limit (body_limit.py): answered as before
                raise
            except Exception as exc:  # reading the body failed: FastAPI's handler says how
                error = exc

                async def failing_receive() -> Message:
                    raise error

                return await full(Request(request.scope, failing_receive))
            values = lean_values(request, body)
            if values is None:
                return await full(request)
            return await endpoint(**values)

        return handler


def lean_candidate(request: Request) -> bool:
    """A JSON request with no dependency overridden (tests override them)."""
    if request.app.dependency_overrides:
        return False
    return sends_json(request)


def lean_values(request: Request, body: bytes) -> dict[str, Any] | None:
    """The endpoint's arguments for a good request, or None: anything irregular (no body, bad
    JSON, an invalid preset or parameter, or an error no one expected) is left to FastAPI's
    handler, which reads the same cached body and answers as it always has."""
    if not body:
        return None
    try:
        preset = Preset.model_validate(json.loads(body))
        query = RenderQuery.model_validate(dict(request.query_params))
    except Exception:
        return None
    state = request.app.state
    return {
        "preset": preset,
        "request": request,
        "service": state.render,
        "settings": state.settings,
        **{name: getattr(query, name) for name in RenderQuery.model_fields},
    }


async def render(
    preset: Preset,
    request: Request,
    service: ServiceDep,
    settings: SettingsDep,
    target: TargetQuery = "final",
    time: TimeQuery = 0.0,
    format: FormatQuery = "png",
    x: XQuery = None,
    y: YQuery = None,
    hidden: HiddenQuery = False,
    underlay: UnderlayQuery = False,
) -> Response:
    """Render an inline preset (the body) and answer the PNG, or with ``format=json-probe`` the
    target's stored values at one pixel: ``{rgba, precision}`` (``8-bit`` targets hold steps of
    1/255, ``float16`` and ``float32`` ones the value as stored), plus ``normal`` (the vector
    2c-1), or ``depth`` (as the G-buffer stores it, 0..1 from the near to the far plane) and
    ``view_depth`` (scene units).
    A stored value that is not a finite number (a float target holding ±Inf or NaN) is the
    string ``"inf"``, ``"-inf"`` or ``"nan"``. ``format=svg`` or ``pdf`` answers the preset's
    explicit-edges drawing with hidden lines removed: one group per edge class, each polyline
    one path, in output pixels."""
    check_renderable(preset, target, settings)
    # A parameter the asked format does not take is named, not ignored.
    for name, given, takes in (
        ("hidden", hidden, ("svg", "pdf")),
        ("underlay", underlay, ("svg", "pdf")),
        ("x", x is not None, ("json-probe",)),
        ("y", y is not None, ("json-probe",)),
    ):
        if given and format not in takes:
            msg = f"{name} is for format={' or '.join(takes)}, not {format}"
            raise HTTPException(422, [problem(["query", name], msg)])
    if format in ("svg", "pdf"):
        if target != "final":
            msg = f"format={format} draws the visible edges of the final frame; target is for png"
            raise HTTPException(422, [problem(["query", "target"], msg)])
        try:
            reply = await unless_disconnected(
                request, service.vector(preset, format, time, hidden=hidden, underlay=underlay)
            )
        except WorkerError as exc:
            raise http_error(exc) from None
        return vector_response(reply)
    if format == "json-probe":
        for name, value, size in (("x", x, preset.width), ("y", y, preset.height)):
            if value is None or value >= size:
                msg = f"json-probe needs {name} in 0..{size - 1} (the image is {size} px)"
                raise HTTPException(422, [problem(["query", name], msg)])
        assert x is not None and y is not None
        try:
            reply = await unless_disconnected(request, service.probe(preset, target, time, x, y))
        except WorkerError as exc:
            raise http_error(exc) from None
        reply.pop("ok", None)
        return JSONResponse(json_numbers(reply), headers={"Cache-Control": "no-store"})
    if format in ("exr", "png16"):
        if format == "png16" and target not in PNG16_TARGETS:
            msg = f"format=png16 is for target {' or '.join(PNG16_TARGETS)} (the G-buffer's views)"
            raise HTTPException(422, [problem(["query", "target"], msg)])
        try:
            reply = await unless_disconnected(request, service.image(preset, target, time, format))
        except WorkerError as exc:
            raise http_error(exc) from None
        return image_response(reply)
    try:
        # A render still queued when its client hangs up leaves the queue (api/disconnect.py).
        reply = await unless_disconnected(request, service.render(preset, target, time))
    except WorkerError as exc:
        raise http_error(exc) from None
    return png_response(reply)


# The lean path passes the query's fields by name: the endpoint's query parameters are exactly
# RenderQuery's (a parameter added to one only would silently take its default there).
assert [*inspect.signature(render).parameters][4:] == [*RenderQuery.model_fields]

router.add_api_route(
    "/render",
    render,
    methods=["POST"],
    route_class_override=LeanRenderRoute,
    response_class=Response,
    responses={
        **PNG_RESPONSES,
        **error_responses(*JSON_BODY_CODES),
        200: {
            "content": {
                **PNG_RESPONSES[200]["content"],
                "application/json": {"schema": {"type": "object"}},
                "image/svg+xml": {"schema": {"type": "string"}},
                "application/pdf": {"schema": {"type": "string", "format": "binary"}},
                "image/x-exr": {"schema": {"type": "string", "format": "binary"}},
            },
            "description": "The rendered image, (format=json-probe) one pixel's values, "
            "(format=svg, pdf) the visible edges as a vector drawing, (format=exr) the "
            "target's stored values as OpenEXR, or (format=png16) a 16-bit PNG",
        },
    },
    dependencies=[JsonDep],
)
