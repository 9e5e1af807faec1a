"""What crosses the pipe between the web process and a render worker."""

from __future__ import annotations

import json
from dataclasses import dataclass
from enum import StrEnum
from multiprocessing.connection import Connection
from typing import Any, Literal, NotRequired, TypedDict

from ..config import DEFAULT_MAX_VECTOR_EDGES, Settings


@dataclass(frozen=True)
class WorkerConfig:
    """Plain, picklable settings a worker needs (its environment is the parent's, handed over at
    its start: entry.py)."""

    shaders_dir: str
    meshes_dir: str
    uploads_dir: str
    textures_dir: str
    egl_device: int | None
    llvmpipe_threads: int | None
    max_triangles: int
    png_compress_level: int
    cache_dir: str | None = None  # prepared meshes on disk (server/render/meshes/disk_cache.py)
    target_cache_bytes: int = 512 * 1024 * 1024  # render targets kept between frames
    max_vector_edges: int = DEFAULT_MAX_VECTOR_EDGES  # the vector export's mesh limit
    # Modules the worker imports at its start, each of which may add jobs to its table
    # (server/worker/process.py, JOBS): tests/worker_jobs.py adds a job that takes a known time.
    job_modules: tuple[str, ...] = ()

    @classmethod
    def from_settings(cls, s: Settings) -> WorkerConfig:
        return cls(
            str(s.shaders_dir),
            str(s.meshes_dir),
            str(s.uploads_dir),
            str(s.textures_dir),
            s.egl_device,
            s.llvmpipe_threads,
            s.max_triangles,
            s.png_compress_level,
            str(s.cache_dir),
            s.target_cache_mb * 1024 * 1024,
            s.max_vector_edges,
        )


# The top-level key of a message that lists its byte strings sent after it, as they are.
RAW_KEYS = "_raw"
# Byte strings from this size on are sent raw (below, inside the pickle).
RAW_MIN_BYTES = 256 * 1024


def raw_keys(message: dict[str, Any]) -> list[str]:
    """The keys of ``message``'s byte strings that ``send_message`` sends raw, after it."""
    return [
        k
        for k, v in message.items()
        if isinstance(v, bytes | bytearray) and len(v) >= RAW_MIN_BYTES
    ]


def send_message(conn: Connection, message: dict[str, Any]) -> None:
    """Send a job or a reply. Its byte strings (a PNG, an SVG, an uploaded mesh) go after it
    with ``send_bytes``, not inside its pickle: pickling copies them, twice over for the
    reader, which costs milliseconds per megabyte (bench/README.md). Only large
    ones: each goes in a message of its own, and for a few KiB (a toon PNG at 512² is ~7 KiB)
    the extra send and receive cost more than the copy."""
    if RAW_KEYS in message:
        raise ValueError(f"{RAW_KEYS!r} is the protocol's own key")
    raw = raw_keys(message)
    if not raw:
        conn.send(message)
        return
    conn.send({**{k: v for k, v in message.items() if k not in raw}, RAW_KEYS: raw})
    for key in raw:
        conn.send_bytes(message[key])


def recv_message(conn: Connection) -> dict[str, Any]:
    """Receive what ``send_message`` sent (raises EOFError or OSError as ``recv`` does)."""
    message = conn.recv()
    for key in message.pop(RAW_KEYS, ()):
        message[key] = conn.recv_bytes()
    return message


class Op(StrEnum):
    """What a job asks of a worker (its ``op``); the worker answers one reply per job."""

    GL = "gl"  # the GL context's description
    RENDER = "render"  # a frame as PNG
    PROBE = "probe"  # one pixel's stored values
    IMAGE = "image"  # a frame as JPEG, WebP, TIFF, OpenEXR or 16-bit PNG (render/image_formats.py)
    VECTOR = "vector"  # the visible edges as SVG or PDF
    INSPECT_MESH = "inspect_mesh"  # parse an uploaded mesh (where a hostile file can be killed)
    MESH_EDGES = "mesh_edges"  # the edge classes preprocessing finds
    INSPECT_IMAGE = "inspect_image"  # decode an uploaded image
    STOP = "stop"  # end the worker's loop (no reply)


# The jobs, one model each: what crosses the pipe is these dicts (pickled), typed here.
class GlJob(TypedDict):
    op: Literal[Op.GL]


class FrameJob(TypedDict):
    """What every job that renders a frame carries: the preset as JSON data (the worker
    validates it), the target, the time."""

    preset: dict[str, Any]
    target: str
    time: float


class RenderJob(FrameJob):
    """A frame as PNG; Shadertoy's mouse and frame number where the stream sends them."""

    op: Literal[Op.RENDER]
    mouse: NotRequired[list[float]]
    frame: NotRequired[int]


class ProbeJob(FrameJob):
    op: Literal[Op.PROBE]
    x: int
    y: int


class ImageJob(FrameJob):
    """A frame in another format than the 8-bit PNG (jpeg, webp, tiff: the 8-bit frame; exr,
    png16: the target's stored values)."""

    op: Literal[Op.IMAGE]
    format: str
    quality: NotRequired[int | None]


class VectorJob(FrameJob):
    op: Literal[Op.VECTOR]
    format: str
    hidden: bool
    underlay: bool


class InspectMeshJob(TypedDict):
    op: Literal[Op.INSPECT_MESH]
    data: bytes
    suffix: str


class MeshEdgesJob(TypedDict):
    op: Literal[Op.MESH_EDGES]
    mesh: dict[str, Any]
    crease_angle: float


class InspectImageJob(TypedDict):
    op: Literal[Op.INSPECT_IMAGE]
    ref: str


Job = (
    GlJob
    | RenderJob
    | ProbeJob
    | ImageJob
    | VectorJob
    | InspectMeshJob
    | MeshEdgesJob
    | InspectImageJob
)


def render_job(preset: dict[str, Any], target: str = "final", time: float = 0.0) -> RenderJob:
    """A render job: the preset as JSON data (the worker validates it), the target, the time."""
    return RenderJob(op=Op.RENDER, preset=preset, target=target, time=time)


def warm_job(settings: Settings) -> RenderJob | None:
    """The render of ``settings.warm_preset`` as it is on disk, or None when there is none or
    its file cannot be read (a preset that does not validate is still sent: the worker answers
    an error, and is warm all the same)."""
    if not settings.warm_preset:
        return None
    try:
        data = json.loads((settings.presets_dir / f"{settings.warm_preset}.json").read_bytes())
    except (OSError, ValueError):
        return None
    return render_job(data) if isinstance(data, dict) else None


class WorkerError(Exception):
    """A job failed; ``kind`` says how (shader, preset, mesh, target, internal, ...)."""

    def __init__(self, kind: str, detail: Any) -> None:
        super().__init__(f"{kind}: {detail}")
        self.kind = kind
        self.detail = detail


class WorkerTimeout(WorkerError):
    """The job ran past its deadline; the worker was killed and replaced."""


class WorkerCrashed(WorkerError):
    """The worker died during the job (killed from outside, or the driver crashed)."""
