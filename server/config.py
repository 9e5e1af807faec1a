"""Settings read from ``TOONLAB_*`` environment variables (one place, shared by all processes).

Each field ``name`` is read from ``TOONLAB_NAME`` (any case) unless given as an argument; a
list, tuple, set or dict is written as JSON (``TOONLAB_ALLOWED_HOSTS='["box.local"]'``). Read
by the model itself rather than pydantic-settings, whose import alone took 45-80 ms of every
process's start (the web process and the render workers' fork server both read settings:
bench/README.md).
"""

from __future__ import annotations

import json
import os
from functools import lru_cache
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

ENV_PREFIX = "TOONLAB_"

REPO_ROOT = Path(__file__).resolve().parent.parent
# The largest mesh a vector export (SVG, PDF) takes, in edges: measured in bench/vector_export.py
# to finish in well under the default 5 s render deadline on a loaded 2-core machine.
DEFAULT_MAX_VECTOR_EDGES = 600_000


class Settings(BaseModel):
    model_config = ConfigDict(extra="ignore")

    host: str = Field(
        "127.0.0.1", description="Address to bind; anything but loopback needs --expose"
    )
    port: int = Field(8000, ge=1, le=65535)
    allowed_hosts: list[str] = Field(
        default_factory=list,
        description="Extra Host header names allowed besides localhost, 127.0.0.1 and [::1]",
    )
    shaders_dir: Path = REPO_ROOT / "shaders"
    presets_dir: Path = REPO_ROOT / "presets"
    web_dir: Path = REPO_ROOT / "web"
    meshes_dir: Path = Field(
        REPO_ROOT / "meshes", description="Folder of user meshes named by file"
    )
    uploads_dir: Path = Field(REPO_ROOT / "var" / "uploads", description="Where uploads are kept")
    textures_dir: Path = Field(
        REPO_ROOT / "textures", description="Folder of user images (tone maps, ramps) named by file"
    )
    golden_dir: Path = REPO_ROOT / "tests" / "golden"
    cache_dir: Path = Field(
        REPO_ROOT / "var" / "cache",
        description="Prepared meshes kept across render worker restarts (TOONLAB_CACHE_DIR)",
    )

    egl_device: int | None = Field(
        None, description="EGL device index (TOONLAB_EGL_DEVICE); unset picks the default display"
    )
    llvmpipe_threads: int | None = Field(
        None, ge=1, le=16, description="llvmpipe rasteriser threads; unset: 4 per core, max 16"
    )
    warm_preset: str = Field(
        "cel-two-tone-teapot",
        description="Preset (a name in presets_dir) the first render worker renders once as it "
        "starts, so that the page's first frame finds its programs compiled and its mesh loaded "
        "(TOONLAB_WARM_PRESET; empty: none)",
    )
    job_deadline_s: float = Field(5.0, gt=0, le=600, description="Per-render deadline")
    sheet_deadline_s: float = Field(
        120.0, gt=0, le=3600, description="Longest a contact sheet may take, all its cells"
    )
    batch_deadline_s: float = Field(
        120.0,
        gt=0,
        le=3600,
        description="Per-render deadline of batch jobs (regress, sweep, render --frames), longer "
        "than the interactive one: a frame past it is too slow for this renderer",
    )
    worker_start_timeout_s: float = Field(60.0, gt=0)
    max_size: int = Field(2048, ge=16, le=8192, description="Largest output width or height")
    max_upload_bytes: int = Field(64 * 1024 * 1024, ge=1024)
    max_json_bytes: int = Field(
        8 * 1024 * 1024,
        ge=1024,
        description="Largest JSON request body, refused with 413 before it is parsed",
    )
    max_triangles: int = Field(2_000_000, ge=1)
    max_vector_edges: int = Field(
        DEFAULT_MAX_VECTOR_EDGES,
        ge=1,
        description="Largest mesh, in edges, that a vector export (SVG, PDF) takes; more is a 422",
    )
    token: str | None = Field(
        None, description="Fixed API token for write requests; a new one each launch if unset"
    )
    png_compress_level: int = Field(1, ge=0, le=9)
    target_cache_mb: int = Field(
        512,
        ge=0,
        le=1 << 20,
        description="Render targets a worker keeps between frames, in MiB (a frame always gets "
        "what it needs; what is free beyond this after it is released)",
    )

    @model_validator(mode="before")
    @classmethod
    def _environment(cls, data: Any) -> Any:
        """The environment's values under the arguments (an argument wins)."""
        if not isinstance(data, dict):
            return data
        env = {k.upper(): v for k, v in os.environ.items() if k.upper().startswith(ENV_PREFIX)}
        out = {}
        for name, info in cls.model_fields.items():
            raw = env.get(ENV_PREFIX + name.upper())
            if raw is None or name in data:
                continue
            out[name] = _json(raw) if _is_json(info.annotation) else raw
        return {**out, **data}


def _is_json(annotation: Any) -> bool:
    """A collection field (``X | None`` too): its variable is JSON."""
    if getattr(annotation, "__origin__", None) in (list, tuple, set, dict):
        return True
    return any(_is_json(a) for a in getattr(annotation, "__args__", ()) if a is not type(None))


def _json(raw: str) -> Any:
    """A collection's variable is JSON; what is not JSON goes to validation as the string it
    is (and is refused there, naming the variable's field)."""
    try:
        return json.loads(raw)
    except ValueError:
        return raw


@lru_cache
def get_settings() -> Settings:
    return Settings()
