"""The render worker: the only process that owns a GL context.

Forked by multiprocessing's fork server (fork_server.py), which has imported the render core
but never made a GL context (a process that has one cannot be forked: moderngl hangs after
fork, moderngl#414). It answers one job at a time over a Pipe; a job that overruns its deadline is
not stopped here but by the parent, which kills this process (only that stops a shader that is
running on llvmpipe's threads or hanging a GPU).
"""

from __future__ import annotations

import importlib
import os
import time
import traceback
from collections.abc import Callable
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from ..pipeline import build_graph
from ..preset import MeshSpec, Preset, clean_errors
from ..render import malloc_tuning
from ..render.camera import camera_matrices
from ..render.gl_context import create_context, describe
from ..render.image_format_names import EIGHT_BIT_FORMATS, FORMATS, PNG16_TARGETS
from ..render.image_formats import encode_8bit, encode_exr, encode_png16, to_uint16
from ..render.image_refs import ParameterError
from ..render.images import load_user_image
from ..render.meshes import disk_cache
from ..render.meshes.edges import DEFAULT_CREASE_ANGLE, edge_table
from ..render.meshes.loader import MeshError, read_mesh_file
from ..render.plan import GBUFFER
from ..render.png import encode_frame
from ..render.renderer import DrawRefusedError, Frame, Renderer, TargetError, UniformError
from ..render.shader_errors import ShaderBuildError
from ..render.shader_source import SourceError
from ..render.target_pool import Target
from ..render.vector import VectorLimitError
from ..start_marks import mark
from .protocol import Op, WorkerConfig, recv_message, send_message
from .vector_job import VectorSourceError, vector_job


class ProbeError(ValueError):
    """A probe outside the image."""


class ImageFormatError(ValueError):
    """An image format that cannot be written, or not of that target."""


# Errors caused by what the user sent, by kind (server/api/errors.py maps kinds to statuses).
USER_ERRORS: tuple[tuple[type[Exception], str], ...] = (
    (MeshError, "mesh"),
    (TargetError, "target"),
    (UniformError, "uniform"),
    (ProbeError, "probe"),
    (ImageFormatError, "format"),
    (VectorLimitError, "limit"),
    (VectorSourceError, "vector"),
    (DrawRefusedError, "gl"),
)


def start_renderer(config: WorkerConfig) -> Renderer:
    """This process's GL context and the render core on it (the forked worker's, and each Ray
    actor's: server/batch/ray_backend.py). Raises when no context can be made."""
    for module in config.job_modules:  # each may add to JOBS
        importlib.import_module(module)
    ctx = create_context(config.egl_device, config.llvmpipe_threads)
    disk_cache.configure(Path(config.cache_dir, "meshes") if config.cache_dir else None)
    return Renderer(
        ctx,
        Path(config.shaders_dir),
        Path(config.meshes_dir),
        Path(config.uploads_dir),
        config.max_triangles,
        Path(config.textures_dir),
        planner=build_graph,
        target_cache_bytes=config.target_cache_bytes,
    )


# After this long without a job a worker gives back the freed heap it keeps for the next frame
# (render/malloc_tuning.py): an idle server holds its programs and meshes, not a frame's buffers.
IDLE_TRIM_S = 2.0


def worker_main(conn: Connection, config: WorkerConfig, dormant: bool = False) -> None:
    """What the worker process runs (through entry.py). A dormant worker (the warm spare) says
    it is there and waits for ``wake`` before it makes its GL context: a context is most of a
    worker's memory (bench/README.md), and making one takes tens of milliseconds."""
    if dormant:
        try:
            conn.send({"ok": True, "dormant": True, "pid": os.getpid()})
            if conn.recv().get("op") != "wake":
                return
        except (EOFError, OSError):  # the parent is gone
            return
    # Before the context: llvmpipe's frames allocate under these settings. Here, not in
    # start_renderer: this loop trims what they keep when idle (a Ray actor has no such loop).
    malloc_tuning.tune()
    try:
        renderer = start_renderer(config)
    except Exception as exc:
        conn.send({"ok": False, "kind": "startup", "detail": str(exc)})
        return
    conn.send({"ok": True, "ready": True, "pid": os.getpid(), "gl": describe(renderer.ctx)})
    mark("worker: context ready")
    trimmed = False
    answered = 0
    while True:
        try:
            if not trimmed and not conn.poll(IDLE_TRIM_S):
                malloc_tuning.trim()  # idle: what the next frame would reuse goes back
                trimmed = True
            job = recv_message(conn)
            trimmed = False
        except (EOFError, OSError):
            return
        if job.get("op") == Op.STOP:
            return
        began = time.perf_counter()
        reply = handle(renderer, job, config)
        # The job in this process, from its receipt to its reply: the round trip less this is
        # the pipe both ways and the web side's wait (bench/frame_phases.py).
        reply["job_ms"] = (time.perf_counter() - began) * 1000.0
        if answered < 2:  # the warm-up job, then the first one asked for (cold_start.py)
            answered += 1
            mark(f"worker: job {answered} done")  # before the reply: the parent sees it after
        send_message(conn, reply)


def gl_job(renderer: Renderer, job: dict[str, Any], config: WorkerConfig) -> dict[str, Any]:
    return {"ok": True, "gl": describe(renderer.ctx)}


def inspect_mesh_job(
    renderer: Renderer, job: dict[str, Any], config: WorkerConfig
) -> dict[str, Any]:
    """Parse an upload here, where a hostile file can be killed."""
    read = read_mesh_file(job["data"], job["suffix"], "upload", config.max_triangles)
    return {"ok": True, **read.describe()}


def inspect_image_job(
    renderer: Renderer, job: dict[str, Any], config: WorkerConfig
) -> dict[str, Any]:
    """Decode an upload here, for the same reason."""
    folders = {"file": Path(config.textures_dir), "upload": Path(config.uploads_dir)}
    pixels = load_user_image(job["ref"], folders, loc=("image",))
    return {"ok": True, "width": int(pixels.shape[1]), "height": int(pixels.shape[0])}


def handle(renderer: Renderer, job: dict[str, Any], config: WorkerConfig) -> dict[str, Any]:
    op = job.get("op")
    handler = JOBS.get(op) if isinstance(op, str) else None
    if handler is None:
        return {"ok": False, "kind": "bad_job", "detail": f"unknown op {op!r}"}
    try:
        return handler(renderer, job, config)
    except ShaderBuildError as exc:
        return {"ok": False, "kind": "shader", "detail": [e.as_dict() for e in exc.errors]}
    except SourceError as exc:
        return {"ok": False, "kind": "shader", "detail": [{**exc.as_dict(), "severity": "error"}]}
    except ValidationError as exc:
        return {
            "ok": False,
            "kind": "preset",
            "detail": clean_errors(list(exc.errors())),
        }
    except ParameterError as exc:  # a list with loc, like a validation error: names the parameter
        return {"ok": False, "kind": exc.kind, "detail": exc.as_errors()}
    except Exception as exc:
        for cls, kind in USER_ERRORS:
            if isinstance(exc, cls):
                return {"ok": False, "kind": kind, "detail": str(exc)}
        # A bug: report it, keep serving.
        return {
            "ok": False,
            "kind": "internal",
            "detail": f"{type(exc).__name__}: {exc}",
            "traceback": traceback.format_exc(),
        }


def _render(
    renderer: Renderer, job: dict[str, Any], keep: tuple[str, ...] = ()
) -> tuple[Preset, Frame]:
    preset = Preset.model_validate(job["preset"])
    mouse = tuple(float(m) for m in job.get("mouse", (0.0, 0.0, 0.0, 0.0)))
    frame = renderer.render(
        preset,
        job.get("target", "final"),
        float(job.get("time", 0.0)),
        (mouse[0], mouse[1], mouse[2], mouse[3]),
        int(job.get("frame", 0)),
        keep=keep,
    )
    return preset, frame


def render_job(renderer: Renderer, job: dict[str, Any], config: WorkerConfig) -> dict[str, Any]:
    preset, frame = _render(renderer, job)
    start = time.perf_counter()
    png = encode_frame(frame.pixels, config.png_compress_level)
    encode_ms = (time.perf_counter() - start) * 1000.0
    error = renderer.ctx.error
    return {
        "ok": True,
        "png": png,
        "width": preset.width,
        "height": preset.height,
        "render_ms": frame.render_ms,
        "readback_ms": frame.readback_ms,
        "encode_ms": encode_ms,
        "precision": precision(renderer.last_output),  # the page offers EXR of a float one
        "built": frame.built,
        "passes": frame.passes,
        "gl_error": error,
    }


def _render_stored(renderer: Renderer, job: dict[str, Any]) -> tuple[Preset, Frame, Target]:
    """Render the job's target and give the target that holds its stored values: the asked
    one, or for normal and depth the G-buffer itself (depth's view is only a picture)."""
    target = job.get("target", "final")
    keep = ("normal",) if target in PNG16_TARGETS else ()
    preset, frame = _render(renderer, job, keep)
    source = renderer.last_targets[GBUFFER] if target in PNG16_TARGETS else renderer.last_output
    assert source is not None
    return preset, frame, source


def precision(target: Target) -> str:
    """What a target's texels hold: "8-bit" (steps of 1/255), "float16" or "float32"."""
    return {"f1": "8-bit", "f2": "float16"}.get(target.textures[0].dtype, "float32")


# What each channel of an EXR holds, by target (others: the target's own RGBA).
EXR_CHANNELS = {
    "normal": "R, G, B: view-space normal n * 0.5 + 0.5; A: linear depth, 0 at the near plane "
    "and 1 at the far (the G-buffer)",
    "depth": "A: linear depth, 0 at the near plane and 1 at the far; R, G, B: view-space "
    "normal n * 0.5 + 0.5 (the G-buffer)",
}


def image_job(
    renderer: Renderer, job: dict[str, Any], config: WorkerConfig
) -> dict[str, Any]:
    """The target as JPEG, WebP or TIFF (the 8-bit frame, as the PNG shows it), as OpenEXR
    (its stored values: half or float as the target holds them, an 8-bit one's as value/255,
    read as json-probe reads them), or as a 16-bit PNG of the G-buffer's normal or depth."""
    fmt = job["format"]
    target = job.get("target", "final")
    if fmt not in FORMATS:
        raise ImageFormatError(f"unknown image format {fmt!r}; use one of {', '.join(FORMATS)}")
    if fmt == "png16" and target not in PNG16_TARGETS:
        raise ImageFormatError(
            f"a 16-bit PNG is of the G-buffer's {' or '.join(PNG16_TARGETS)}, not {target!r}"
        )
    if fmt in EIGHT_BIT_FORMATS:
        preset, frame = _render(renderer, job)
        start = time.perf_counter()
        data = encode_8bit(frame.pixels, fmt, job.get("quality"))
        held = "8-bit"
    else:
        preset, frame, source = _render_stored(renderer, job)
        start = time.perf_counter()
        values = renderer.read_float(source)
        held = precision(source)
        if fmt == "png16":
            g = to_uint16(values[..., 3] if target == "depth" else values[..., :3])
            data = encode_png16(g)
        else:
            attributes = {
                "toonlab:target": target,
                "toonlab:precision": held,
                "toonlab:channels": EXR_CHANNELS.get(target, "R, G, B, A: the target's RGBA"),
                "toonlab:renderer": str(renderer.ctx.info.get("GL_RENDERER")),
                "toonlab:preset": preset.name,
                "toonlab:time": f"{float(job.get('time', 0.0)):g}",
            }
            stored = values.astype(np.float16) if held == "float16" else values
            data = encode_exr(stored, attributes)
    return {
        "ok": True,
        "data": data,
        "format": fmt,
        "media_type": FORMATS[fmt],
        "precision": held,
        "width": preset.width,
        "height": preset.height,
        "render_ms": frame.render_ms,
        "encode_ms": (time.perf_counter() - start) * 1000.0,
        "built": frame.built,
        "passes": frame.passes,
    }


def probe_job(
    renderer: Renderer, job: dict[str, Any], config: WorkerConfig
) -> dict[str, Any]:
    """The raw float values of the asked target at one pixel (x right, y down from the top):
    the target's RGBA as stored (8-bit targets in steps of 1/255), the normal as the vector,
    depth as the G-buffer's linear depth."""
    target = job.get("target", "final")
    preset, frame, source = _render_stored(renderer, job)
    x, y = int(job["x"]), int(job["y"])
    if not (0 <= x < preset.width and 0 <= y < preset.height):
        raise ProbeError(f"x, y must be inside the {preset.width}x{preset.height} image")
    value = [float(v) for v in renderer.read_float(source)[y, x]]
    reply: dict[str, Any] = {
        "ok": True,
        "target": target,
        "x": x,
        "y": y,
        "rgba": value,
        "precision": precision(source),
        "render_ms": frame.render_ms,
        "passes": frame.passes,
    }
    if target == "normal":
        reply["normal"] = [2.0 * c - 1.0 for c in value[:3]]
    if target == "depth":  # stored between the near and far planes; also in scene units
        cam = camera_matrices(preset.scene.camera, preset.width, preset.height)
        reply["depth"] = value[3]
        reply["view_depth"] = cam.near + value[3] * (cam.far - cam.near)
    return reply


def mesh_edges_job(
    renderer: Renderer, job: dict[str, Any], config: WorkerConfig
) -> dict[str, Any]:
    """Counts of each edge class of a mesh (validated by the preset model's MeshSpec)."""
    spec = MeshSpec.model_validate(job["mesh"])
    angle = float(job.get("crease_angle", DEFAULT_CREASE_ANGLE))
    mesh = renderer.mesh(spec.source, spec.detail, spec.up)
    return {
        "ok": True,
        "source": spec.source,
        "detail": spec.detail,
        "crease_angle": angle,
        "triangles": mesh.triangle_count,
        "vertices": mesh.vertex_count,
        "edges": edge_table(mesh, angle).counts(),
    }


JobHandler = Callable[[Renderer, dict[str, Any], WorkerConfig], dict[str, Any]]
# Each job's handler by its op (protocol.Op), all of one signature; WorkerConfig.job_modules
# may add more.
JOBS: dict[str, JobHandler] = {
    Op.GL: gl_job,
    Op.RENDER: render_job,
    Op.PROBE: probe_job,
    Op.IMAGE: image_job,
    Op.VECTOR: vector_job,
    Op.INSPECT_MESH: inspect_mesh_job,
    Op.MESH_EDGES: mesh_edges_job,
    Op.INSPECT_IMAGE: inspect_image_job,
}
