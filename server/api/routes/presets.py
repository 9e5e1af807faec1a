"""The preset store over REST: list, read, render, save (atomically), delete."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import Path, Request, Response
from pydantic import ValidationError

from ...golden_files import golden_path
from ...golden_tolerance import read_preset_tolerance
from ...preset import NAME_RE, Preset, clean_errors
from ...preset_store import PresetNameError, PresetStore
from ...render_limits import check_renderable
from ...worker.protocol import WorkerError
from ..deps import JsonDep, ServiceDep, SettingsDep, StoreDep, TokenDep, anchored_pattern
from ..disconnect import unless_disconnected
from ..errors import (
    JSON_BODY_CODES,
    WRITE_CODES,
    api_error,
    error_responses,
    http_error,
    scrub,
    write_error,
)
from .render import PNG_RESPONSES, png_response
from .table import RouteTable

router = RouteTable(prefix="/api/presets", tags=["presets"])

NameParam = Annotated[
    str,
    Path(
        description="Preset name: letters, digits, '_' and '-'",
        pattern=anchored_pattern(NAME_RE),
    ),
]


def _name_error(exc: PresetNameError):
    return api_error(
        422, "name", str(exc), [{"loc": ["path", "name"], "msg": str(exc), "type": "name"}]
    )


def _not_found(name: str):
    return api_error(404, "not_found", f"no preset {name!r}")


def _unusable(name: str, exc: OSError, doing: str):
    """A preset file the OS refuses (a directory named NAME.json, no permission): 409, the
    file named relative to the presets folder."""
    return api_error(
        409, "unusable_file", f"preset file {name}.json cannot be {doing}: {exc.strerror}"
    )


def _load(store: PresetStore, name: str) -> Preset:
    try:
        return store.load(name)
    except PresetNameError as exc:
        raise _name_error(exc) from None
    except FileNotFoundError:
        raise _not_found(name) from None
    except UnicodeDecodeError:
        raise api_error(409, "broken_file", f"preset file {name!r} is not UTF-8 text") from None
    except OSError as exc:
        raise _unusable(name, exc, "read") from None
    except ValidationError as exc:
        raise api_error(
            409,
            "broken_file",
            f"preset file {name!r} does not validate",
            clean_errors(list(exc.errors())),
        ) from None


def summary(preset: Preset) -> dict[str, Any]:
    return {
        "name": preset.name,
        "description": preset.description,
        "technique": preset.material.technique,
        "edges": [entry.technique for entry in preset.edges],
        "post": [entry.technique for entry in preset.post],
        "mesh": preset.scene.mesh.source,
        "size": list(preset.size),
        "url": f"/api/presets/{preset.name}",
        "image": f"/api/presets/{preset.name}.png",
    }


@router.get("")
async def list_presets(store: StoreDep, settings: SettingsDep) -> dict[str, Any]:
    """Every preset in the folder; files that do not validate are listed under ``broken``."""
    good, bad = store.load_all()
    return {"presets": [summary(p) for p in good], "broken": scrub(bad, [settings.presets_dir])}


@router.get(
    "/{name}.png",
    response_class=Response,
    responses={**PNG_RESPONSES, **error_responses(404, 409, 422)},
)
async def preset_png(
    name: NameParam, request: Request, store: StoreDep, service: ServiceDep, settings: SettingsDep
) -> Response:
    preset = _load(store, name)
    check_renderable(preset, "final", settings)
    try:  # a page that went away leaves its thumbnails' queue (api/disconnect.py)
        reply = await unless_disconnected(request, service.render(preset, cache=True))
    except WorkerError as exc:
        raise http_error(exc) from None
    return png_response(reply)


@router.get(
    "/{name}/golden.png",
    response_class=Response,
    responses={
        200: {"content": {"image/png": {}}, "description": "The golden image"},
        **error_responses(404, 422),
    },
)
async def preset_golden(name: NameParam, settings: SettingsDep) -> Response:
    """The preset's golden image in tests/golden/ as `toonlab regress` compares it (read-only:
    only `toonlab regress --update` writes goldens)."""
    path = golden_path(settings.golden_dir, name)
    try:
        data = path.read_bytes()
    except OSError:
        raise api_error(404, "not_found", f"no golden image for preset {name!r}") from None
    return Response(data, media_type="image/png", headers={"Cache-Control": "no-store"})


@router.get("/{name}/golden-tolerance", responses=error_responses(422))
async def preset_golden_tolerance(name: NameParam, settings: SettingsDep) -> dict[str, Any]:
    """How `toonlab regress` judges this preset against its golden: its own tolerance
    (``tests/golden/NAME.tolerance.json``: the values it changes and why), or none (``own``
    false: regress's defaults). A file regress cannot use is named in ``problem`` (regress fails
    the preset on it), so that the page's compare view still judges by the defaults."""
    try:
        found = read_preset_tolerance(settings.golden_dir, name)
    except ValueError as exc:
        return {"name": name, "own": False, "overrides": {}, "reason": "", "problem": str(exc)}
    overrides, reason = found or ({}, "")
    return {
        "name": name,
        "own": found is not None,
        "overrides": overrides,
        "reason": reason,
        "problem": None,
    }


@router.get("/{name}", responses=error_responses(404, 409, 422))
async def get_preset(name: NameParam, store: StoreDep) -> dict[str, Any]:
    return _load(store, name).model_dump(mode="json")


@router.put(
    "/{name}",
    dependencies=[TokenDep, JsonDep],
    responses={
        201: {"description": "Created: a new preset"},
        **error_responses(403, *WRITE_CODES, *JSON_BODY_CODES),
    },
)
async def put_preset(
    name: NameParam, preset: Preset, store: StoreDep, response: Response
) -> dict[str, Any]:
    """Save (create or replace); the path's name wins over the body's."""
    try:
        store.path(name)
    except PresetNameError as exc:
        raise _name_error(exc) from None
    preset = preset.model_copy(update={"name": name})
    try:
        created = store.save(preset)
    except OSError as exc:  # a full disk is a 507, other refusals a 409
        raise write_error(f"preset file {name}.json", exc) from None
    response.status_code = 201 if created else 200
    return preset.model_dump(mode="json")


@router.delete(
    "/{name}",
    status_code=204,
    dependencies=[TokenDep],
    responses=error_responses(403, 404, 409, 422),
)
async def delete_preset(name: NameParam, store: StoreDep) -> Response:
    try:
        store.delete(name)
    except PresetNameError as exc:
        raise _name_error(exc) from None
    except FileNotFoundError:
        raise _not_found(name) from None
    except OSError as exc:
        raise _unusable(name, exc, "deleted") from None
    return Response(status_code=204)
