"""POST /api/sheet: a sweep of a preset over one or two parameters, as a contact sheet.

The same sweep as ``toonlab sweep`` (server/batch/sweep.py), rendered cell by cell through the
render service (each cell under the render deadline), bounded: at most MAX_CELLS cells of at
most MAX_CELL_SIDE pixels a side. ``format=png`` answers the sheet; ``format=json`` the index
with a URL per cell, served from a small in-memory store of the last few sheets.
"""

from __future__ import annotations

import asyncio
import json
import uuid
from collections import OrderedDict
from functools import partial
from typing import Annotated, Any, Literal

from fastapi import Path as PathParam
from fastapi import Request, Response
from pydantic import BaseModel, Field, ValidationError

from ...batch.jobs import Job, Result, failed
from ...batch.sweep import (
    Axis,
    AxisSpec,
    Cell,
    SweepError,
    build_axes,
    entries_axis,
    make_cells,
    range_axis,
    value_axis,
)
from ...config import Settings
from ...failures import Unrenderable
from ...preset import Preset, clean_errors
from ...render_limits import MAX_TIME_S, check_renderable
from ...worker.protocol import WorkerError
from ..deps import JsonDep, ServiceDep, SettingsDep
from ..disconnect import unless_disconnected
from ..errors import (
    JSON_BODY_CODES,
    WORKER_CODES,
    api_error,
    error_responses,
    field_error,
)
from ..render_service import RenderService
from .table import RouteTable

router = RouteTable(prefix="/api", tags=["sheet"])

MAX_CELLS = 81  # a 9 x 9 sweep
MAX_CELL_SIDE = 512
KEEP_SHEETS = 4  # sheets whose cells stay fetchable
SheetId = Annotated[str, PathParam(pattern=r"^[0-9a-f]{32}$", description="From format=json")]
CellIndex = Annotated[str, PathParam(pattern=r"^[0-9]{1,3}$", description="The cell's index")]


class SheetAxis(BaseModel):
    """One axis: a JSON path in the preset and exactly one of range, values or entries."""

    path: str = Field(
        max_length=256, description="Dotted JSON path, e.g. material.params.threshold or edges"
    )
    range: tuple[float, float, int] | None = Field(None, description="[FROM, TO, STEPS]")
    values: list[Any] | None = Field(None, description="Values to set at the path")
    entries: list[dict[str, Any]] | None = Field(
        None, description="Whole technique entries (each may carry a 'label')"
    )


class SheetRequest(BaseModel):
    preset: dict[str, Any] = Field(description="The preset to sweep (as for POST /api/render)")
    params: list[SheetAxis] = Field(min_length=1, max_length=2, description="Columns, rows")
    cell_size: tuple[int, int] = Field((160, 160), description="[width, height] of each cell")
    target: str = "final"
    time: float = Field(0.0, ge=0.0, le=MAX_TIME_S)
    format: Literal["png", "json"] = "png"


def _store(request: Request) -> OrderedDict[str, dict[str, Any]]:
    if not hasattr(request.app.state, "sheets"):
        request.app.state.sheets = OrderedDict()
    return request.app.state.sheets


def _specs(body: SheetRequest) -> list[AxisSpec]:
    specs = []
    for i, a in enumerate(body.params):
        loc: list[str | int] = ["params", i]
        given = [k for k in ("range", "values", "entries") if getattr(a, k) is not None]
        if len(given) != 1:
            raise SweepError(loc, "give exactly one of range, values or entries")
        if a.range is not None:
            spec = AxisSpec(a.path, a.range[2], partial(_range, a.path, a.range, loc))
        elif a.values is not None:
            spec = AxisSpec(a.path, len(a.values), partial(_values, a.path, a.values, loc))
        else:
            entries = a.entries or []
            spec = AxisSpec(a.path, len(entries), partial(_entries, a.path, entries, loc))
        specs.append(spec)
    return specs


def _range(path: str, spec: tuple[float, float, int], loc: list, doc: dict) -> Axis:
    return range_axis(doc, path, *spec, loc)


def _values(path: str, values: list, loc: list, doc: dict) -> Axis:
    return value_axis(doc, path, values, loc)


def _entries(path: str, entries: list, loc: list, doc: dict) -> Axis:
    return entries_axis(doc, path, entries, loc)


def _prepare(
    body: SheetRequest, settings: Settings
) -> tuple[dict, list[Axis], list[Cell], list[Preset]]:
    """The preset, the axes, every cell and its preset model, resolved, validated and checked
    against the server's limits (CPU work: run in a thread). Raises the 422 naming what is
    wrong."""
    w, h = body.cell_size
    try:
        base = Preset.model_validate({**body.preset, "size": [w, h]}).model_dump(mode="json")
    except ValidationError as exc:
        errors = [{**e, "loc": ["body", "preset", *e["loc"]]} for e in clean_errors(exc.errors())]
        raise api_error(422, "validation", "the preset is invalid", errors) from None
    try:
        axes = build_axes(base, _specs(body), MAX_CELLS)
        cells = make_cells(base, axes, MAX_CELLS)
    except SweepError as exc:
        errors = exc.as_errors(["body"])
        raise api_error(422, "validation", errors[0]["msg"], errors) from None
    presets = [Preset.model_validate(cell.preset) for cell in cells]
    for cell, preset in zip(cells, presets, strict=True):  # within the limits, with the target
        try:
            check_renderable(preset, body.target, settings)
        except Unrenderable as exc:
            problem = exc.errors[0]
            loc = ["body", "target"] if problem["loc"][0] == "query" else ["body", "params"]
            msg = f"cell {' '.join(cell.labels)}: {problem['msg']}"
            raise field_error(422, loc, msg) from None
    return base, axes, cells, presets


async def _render_cells(
    service: RenderService,
    cells: list[Cell],
    presets: list[Preset],
    body: SheetRequest,
    results: list[Result],
) -> None:
    """Each cell in turn into ``results``; a failed cell shows its status, the sheet goes on."""
    for cell, preset in zip(cells, presets, strict=True):
        job = Job(cell.index, " ".join(cell.labels), {})
        try:
            reply = await service.render(preset, body.target, body.time)
        except WorkerError as exc:
            results.append(failed(job, exc))
            continue
        results.append(
            Result(job.index, job.label, 200, reply["png"], render_ms=reply["render_ms"])
        )


def _sheet_png(
    axes: list[Axis], cells: list[Cell], results: list[Result], size: tuple[int, int], level: int
) -> bytes:
    """Decode the cells, assemble and encode the sheet (CPU work: run in a thread). Pillow
    and numpy load with the first sheet, not with the web process."""
    from ...batch.sheet import compose
    from ...render.png import encode_png

    return encode_png(compose(axes, cells, results, size), level)


def _index(*args: Any) -> dict[str, Any]:
    """The sheet's JSON index (``batch.sheet.index``: it fits the labels with Pillow), imported
    here, in the thread, so that a first sheet asked as JSON loads Pillow off the event loop."""
    from ...batch.sheet import index

    return index(*args)


@router.post(
    "/sheet",
    response_class=Response,
    responses={
        200: {
            "content": {
                "image/png": {"schema": {"type": "string", "format": "binary"}},
                "application/json": {"schema": {"type": "object"}},
            },
            "description": "The contact sheet (format=png), or its index with cell URLs",
        },
        **error_responses(*JSON_BODY_CODES, *WORKER_CODES),
    },
    dependencies=[JsonDep],
)
async def sheet(
    body: SheetRequest, request: Request, service: ServiceDep, settings: SettingsDep
) -> Response:
    """Render every combination of one or two swept values and answer a labelled sheet.

    The cells render one after another, each under the render deadline; all of them together
    under TOONLAB_SHEET_DEADLINE_S (504 past it). A client that hangs up stops the sheet."""
    w, h = body.cell_size
    for i, a in enumerate(body.params):
        if a.path == "size" or a.path.startswith("size."):  # the sheet sizes its cells itself
            raise field_error(
                422, ["body", "params", i, "path"], "size is set by cell_size; it cannot be swept"
            )
    if not (16 <= w <= MAX_CELL_SIDE and 16 <= h <= MAX_CELL_SIDE):
        raise field_error(422, ["body", "cell_size"], f"each side within 16..{MAX_CELL_SIDE}")
    base, axes, cells, presets = await asyncio.to_thread(_prepare, body, settings)
    results: list[Result] = []
    bound = settings.sheet_deadline_s
    try:
        async with asyncio.timeout(bound):
            await unless_disconnected(
                request, _render_cells(service, cells, presets, body, results)
            )
    except TimeoutError:
        raise api_error(
            504,
            "timeout",
            f"the sheet took longer than its {bound:g} s bound (TOONLAB_SHEET_DEADLINE_S): "
            f"{len(results)} of {len(cells)} cells were done",
        ) from None
    png = await asyncio.to_thread(
        _sheet_png, axes, cells, results, (w, h), settings.png_compress_level
    )
    if body.format == "png":
        return Response(png, media_type="image/png", headers={"Cache-Control": "no-store"})
    sheet_id = uuid.uuid4().hex
    store = _store(request)
    store[sheet_id] = {"sheet": png, "cells": {r.index: r.png for r in results}}
    while len(store) > KEEP_SHEETS:
        store.popitem(last=False)
    files = {r.index: f"/api/sheet/{sheet_id}/{r.index}.png" for r in results if r.png}
    # Fitting the row labels measures text: CPU work, off the event loop like the sheet's.
    record = await asyncio.to_thread(_index, base["name"], axes, cells, results, files, (w, h))
    record["id"] = sheet_id
    record["sheet"] = f"/api/sheet/{sheet_id}.png"
    return Response(
        json.dumps(record), media_type="application/json", headers={"Cache-Control": "no-store"}
    )


def _png(data: bytes | None) -> Response:
    if data is None:
        raise api_error(404, "not_found", "no such sheet or cell (only the last few are kept)")
    return Response(data, media_type="image/png", headers={"Cache-Control": "no-store"})


@router.get("/sheet/{sheet_id}.png", response_class=Response, responses=error_responses(404, 422))
async def sheet_png(sheet_id: SheetId, request: Request) -> Response:
    """A sheet made with format=json."""
    return _png(_store(request).get(sheet_id, {}).get("sheet"))


@router.get(
    "/sheet/{sheet_id}/{cell}.png", response_class=Response, responses=error_responses(404, 422)
)
async def cell_png(sheet_id: SheetId, cell: CellIndex, request: Request) -> Response:
    """One cell of a sheet made with format=json."""
    return _png(_store(request).get(sheet_id, {}).get("cells", {}).get(int(cell)))
