"""A batch job (one worker request) and its result, the same on every backend."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from ..failures import worker_failure
from ..worker.protocol import WorkerError


@dataclass
class Job:
    """One render: ``index`` orders the batch, ``label`` names it in reports, ``request`` is
    the worker job (``{"op": "render", "preset": ..., "target": ..., "time": ...}``)."""

    index: int
    label: str
    request: dict[str, Any]
    deadline: float | None = None  # seconds; None: the backend's default


@dataclass
class Result:
    index: int
    label: str
    status: int  # 200, or the HTTP status the API would answer (422, 502, 504, ...)
    png: bytes | None = None
    kind: str = "ok"  # the worker's error kind (shader, preset, timeout, crashed, ...)
    message: str = ""
    detail: Any = None
    node: str = ""  # the host (and Ray node) that made the image
    renderer: str = ""  # GL_RENDERER | version there
    seconds: float = 0.0  # wall time of the job, as the batch saw it
    render_ms: float = 0.0
    retried_on: list[str] = field(default_factory=list)  # nodes lost while running this job

    @property
    def ok(self) -> bool:
        return self.status == 200

    def summary(self) -> dict[str, Any]:
        """The result without its image, for JSON reports."""
        return {
            "index": self.index,
            "label": self.label,
            "status": self.status,
            "kind": self.kind,
            "message": self.message,
            "node": self.node,
            "renderer": self.renderer,
            "seconds": round(self.seconds, 4),
            "render_ms": round(self.render_ms, 3),
            "retried_on": self.retried_on,
        }


def failed(job: Job, exc: WorkerError, **where: Any) -> Result:
    """A failed job as the API would answer it: status and message from the one failure table
    (server/failures.py)."""
    failure = worker_failure(exc)
    return Result(
        job.index,
        job.label,
        failure.status,
        kind=exc.kind,
        message=failure.message,
        detail=failure.errors,
        **where,
    )


def reply_error(reply: dict[str, Any]) -> WorkerError:
    """The error a worker reply with ``ok: false`` stands for (what WorkerPool.call raises)."""
    return WorkerError(reply.get("kind", "internal"), reply.get("detail"))


class Backend(Protocol):
    """Runs jobs and yields each one's result as it finishes (in any order)."""

    name: str

    def run(self, jobs: list[Job], progress: Any = None) -> list[Result]: ...

    def describe(self) -> dict[str, Any]: ...

    def close(self) -> None: ...
