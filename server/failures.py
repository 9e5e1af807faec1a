"""What a failure means, below every front end: the domain error a render that cannot be made
raises, the table of failure kinds to statuses, and the scrubbing of server paths.

The API (server/api/errors.py), the stream, the CLI and the batch layer all read these; the
API alone turns them into HTTP answers. Nothing here imports FastAPI, so the CLI and the render
worker stay free of it (tests/test_web_imports.py).
"""

from __future__ import annotations

import logging
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .worker.protocol import WorkerCrashed, WorkerError, WorkerTimeout

log = logging.getLogger("toonlab.api")


class Unrenderable(ValueError):
    """A preset the server will not render as asked: a limit of the server's settings or the OS,
    or an unknown target. ``errors``: validation errors (``loc``, ``msg``, ``type``), the first
    naming what is wrong; ``loc`` starts with "body" or "query" as in a REST request."""

    kind = "validation"

    def __init__(self, errors: list[dict[str, Any]]) -> None:
        super().__init__(errors[0]["msg"])
        self.errors = errors

    @property
    def status(self) -> int:
        return STATUS_BY_KIND[self.kind]


def problem(loc: list[str | int], msg: str) -> dict[str, Any]:
    """One validation error, as Pydantic writes them."""
    return {"loc": loc, "msg": msg, "type": "value_error"}


# The status of each failure kind (a worker's error kinds and the domain errors above); a kind
# not listed is a bug: a 500 whose text is logged, never shown.
STATUS_BY_KIND = {
    "validation": 422,
    "shader": 422,
    "preset": 422,
    "mesh": 422,
    "target": 422,
    "uniform": 422,
    "probe": 422,
    "format": 422,
    "image": 422,
    "limit": 422,
    "gl": 422,
    "vector": 422,
    "busy": 503,
    "closed": 503,
    "startup": 503,
}

MESSAGES = {
    "shader": "the shader did not compile or link",
    "preset": "the preset is invalid",
    "mesh": "the mesh cannot be used",
    "target": "unknown render target",
    "image": "a user image cannot be used",
}

INTERNAL_MESSAGE = "unexpected server error; the server's log has the details"


@dataclass(frozen=True)
class Failure:
    """A failed job as a person is told of it: a status, a kind, one line, and the problems."""

    status: int
    kind: str
    message: str
    errors: list[Any] | None = None


def worker_failure(exc: WorkerError) -> Failure:
    """What a worker's error means to whoever asked for the job (an HTTP answer, a batch row)."""
    if isinstance(exc, WorkerTimeout):
        return Failure(504, "timeout", scrub(str(exc.detail)))
    if isinstance(exc, WorkerCrashed):
        return Failure(502, "worker_crashed", scrub(str(exc.detail)))
    status = STATUS_BY_KIND.get(exc.kind)
    if status is None:
        # A bug in the worker (kind "internal" and the like): logged, never shown, since its
        # text may carry paths and internals.
        log.error("render worker error %s: %s", exc.kind, exc.detail)
        return Failure(500, "internal", INTERNAL_MESSAGE)
    if isinstance(exc.detail, list):
        return Failure(status, exc.kind, MESSAGES.get(exc.kind, exc.kind), scrub(exc.detail))
    return Failure(status, exc.kind, scrub(str(exc.detail)))


# -- no server paths in an answer ----------------------------------------------------------------

# Absolute POSIX paths of two or more parts; what is left after the known folders were cut.
ABSOLUTE_PATH_RE = re.compile(r"(?<![\w.~-])(?:/[^\s'\"/:,;()\[\]{}]+){2,}/?")


def scrub(value: Any, roots: Iterable[Path] = ()) -> Any:
    """``value`` (text, or lists and dicts of it) with server paths made relative: a path inside
    one of ``roots`` (the configured folders) relative to it, a root itself by its folder name,
    any other absolute path by its last part."""
    if isinstance(value, str):
        for root in roots:
            for form in {str(root), str(root.resolve())}:
                value = value.replace(form + "/", "").replace(form, root.name)
        return ABSOLUTE_PATH_RE.sub(lambda m: m.group(0).rstrip("/").rsplit("/", 1)[-1], value)
    if isinstance(value, list):
        return [scrub(v, roots) for v in value]
    if isinstance(value, dict):
        return {k: scrub(v, roots) for k, v in value.items()}
    return value
