"""The preset store over REST: list, read, render, save (atomically), delete."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Path, Response
from pydantic import ValidationError

from ...preset import Preset
from ...preset_store import PresetNameError, PresetStore
from ...worker.protocol import WorkerError
from ..deps import JsonDep, ServiceDep, SettingsDep, StoreDep, TokenDep
from ..errors import http_error
from .render import PNG_RESPONSES, check_renderable, png_response

router = APIRouter(prefix="/api/presets", tags=["presets"])

NameParam = Annotated[str, Path(description="Preset name: letters, digits, '_' and '-'")]


def _load(store: PresetStore, name: str) -> Preset:
    try:
        return store.load(name)
    except PresetNameError as exc:
        raise HTTPException(422, {"error": "name", "message": str(exc)}) from None
    except FileNotFoundError:
        raise HTTPException(404, {"error": "not_found", "message": f"no preset {name!r}"}) from None
    except ValidationError as exc:
        raise HTTPException(
            409,
            {
                "error": "broken_file",
                "message": f"preset file {name!r} does not validate",
                "errors": exc.errors(include_url=False, include_input=False),
            },
        ) from None


def summary(preset: Preset) -> dict[str, Any]:
    return {
        "name": preset.name,
        "description": preset.description,
        "technique": preset.material.technique,
        "mesh": preset.scene.mesh.source,
        "size": list(preset.size),
        "url": f"/api/presets/{preset.name}",
        "image": f"/api/presets/{preset.name}.png",
    }


@router.get("")
async def list_presets(store: StoreDep) -> dict[str, Any]:
    """Every preset in the folder; files that do not validate are listed under ``broken``."""
    good, bad = store.load_all()
    return {"presets": [summary(p) for p in good], "broken": bad}


@router.get("/{name}.png", response_class=Response, responses=PNG_RESPONSES)
async def preset_png(
    name: NameParam, store: StoreDep, service: ServiceDep, settings: SettingsDep
) -> Response:
    preset = _load(store, name)
    check_renderable(preset, "final", settings)
    try:
        reply = await service.render(preset, cache=True)
    except WorkerError as exc:
        raise http_error(exc) from None
    return png_response(reply)


@router.get("/{name}")
async def get_preset(name: NameParam, store: StoreDep) -> dict[str, Any]:
    return _load(store, name).model_dump(mode="json")


@router.put("/{name}", dependencies=[TokenDep, JsonDep])
async def put_preset(
    name: NameParam, preset: Preset, store: StoreDep, response: Response
) -> dict[str, Any]:
    """Save (create or replace); the path's name wins over the body's."""
    try:
        store.path(name)
    except PresetNameError as exc:
        raise HTTPException(422, {"error": "name", "message": str(exc)}) from None
    preset = preset.model_copy(update={"name": name})
    created = store.save(preset)
    response.status_code = 201 if created else 200
    return preset.model_dump(mode="json")


@router.delete("/{name}", status_code=204, dependencies=[TokenDep])
async def delete_preset(name: NameParam, store: StoreDep) -> Response:
    try:
        store.delete(name)
    except PresetNameError as exc:
        raise HTTPException(422, {"error": "name", "message": str(exc)}) from None
    except FileNotFoundError:
        raise HTTPException(404, {"error": "not_found", "message": f"no preset {name!r}"}) from None
    return Response(status_code=204)
