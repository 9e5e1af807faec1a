"""The Ray backend: jobs spread over actors on a Ray cluster, each actor one EGL context.

Each actor builds the same render core as the local worker (``start_renderer``) and answers
jobs with the same handler (``server.worker.process.handle``), so a cluster's PNGs are the local
worker's bytes for the same renderer. One job is in flight per actor, so the deadline is the
job's own time: an actor past it is killed (``ray.kill``) and a fresh one started, the job gets
504 and the batch goes on. An actor that dies under a job (its node lost, or killed from
outside) has the job retried on a fresh actor, wherever Ray places it, up to MAX_ATTEMPTS times;
the result names each node lost (``retried_on``).

Actors ask for ``num_gpus=1`` where the cluster has GPUs (one per GPU), one CPU otherwise.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import socket
import time
from pathlib import Path
from typing import Any

from ..config import REPO_ROOT, Settings
from ..worker.protocol import WorkerConfig, WorkerCrashed, WorkerError, WorkerTimeout
from .jobs import Job, Result, failed, reply_error
from .progress import Progress

MAX_ATTEMPTS = 3
FREE_WAIT_S = 5.0
# Not shipped to a remote cluster with the code: large, or not needed to render.
UPLOAD_EXCLUDES = [".git", ".venv", "tests", "web", "web-vendor", "bench", "regress-report"]


def _ray():  # noqa: ANN202 - ray is an optional extra (toonlab[ray])
    try:
        import ray
    except ImportError:
        raise WorkerError(
            "startup", "the Ray backend needs Ray: pip install 'toonlab[ray]'"
        ) from None
    return ray


class RenderActor:
    """Lives in a Ray worker process: one GL context and the render core on it."""

    def __init__(self, config: WorkerConfig, use_gpu: bool) -> None:
        import ray

        from ..render.gl_context import describe
        from ..worker.process import start_renderer

        config = _localised(config)
        if use_gpu and config.egl_device is None and ray.get_gpu_ids():
            # EGL numbers the GPUs as the driver does; Ray hands this actor one of them.
            config = dataclasses.replace(config, egl_device=int(ray.get_gpu_ids()[0]))
        self.config = config
        self.renderer = start_renderer(config)
        gl = describe(self.renderer.ctx)
        self.info = {
            "node": f"{socket.gethostname()}/{ray.get_runtime_context().get_node_id()[:8]}",
            "pid": os.getpid(),
            "renderer": f"{gl['renderer']} | {gl['version']}",
        }

    def describe(self) -> dict[str, Any]:
        return self.info

    def run(self, job: dict[str, Any]) -> dict[str, Any]:
        from ..worker.process import handle

        return handle(self.renderer, job, self.config)


def _localised(config: WorkerConfig) -> WorkerConfig:
    """Folders as this machine has them: the driver's paths where they exist (one machine),
    else the same paths under the uploaded working directory (a remote node)."""
    changes = {}
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if f.name.endswith("_dir") and value and not Path(value).exists():
            with contextlib.suppress(ValueError):
                changes[f.name] = str(Path.cwd() / Path(value).relative_to(REPO_ROOT))
    return dataclasses.replace(config, **changes)


@dataclasses.dataclass
class _Slot:
    actor: Any
    info: dict[str, Any]


class RayBackend:
    name = "ray"

    def __init__(
        self,
        settings: Settings,
        address: str | None = None,
        actors: int | None = None,
        deadline: float | None = None,
    ) -> None:
        ray = _ray()
        self.ray = ray
        self.deadline = deadline if deadline is not None else settings.job_deadline_s
        self.start_timeout = settings.worker_start_timeout_s
        self.config = WorkerConfig.from_settings(settings)
        self.owns_ray = not ray.is_initialized()
        if self.owns_ray:
            if address:  # a cluster elsewhere: ship the code, shaders, meshes and presets
                env = {"working_dir": str(REPO_ROOT), "excludes": UPLOAD_EXCLUDES}
            else:  # a Ray of our own on this machine: its workers import this checkout
                env = {"env_vars": {"PYTHONPATH": str(REPO_ROOT)}}
            # "local": a new Ray of our own even where `ray start` left one (that is --address
            # auto), as the option's help says.
            ray.init(
                address=address or "local",
                include_dashboard=False,
                runtime_env=env,
                log_to_driver=False,
            )
        total = ray.cluster_resources()
        self.gpus = int(total.get("GPU", 0))
        unit = "GPU" if self.gpus else "CPU"
        # What is free (another batch may hold actors; a killed actor's share comes back a
        # moment later): an actor that cannot be placed would wait for its start timeout.
        want, until = actors or int(total.get(unit, 1)), time.monotonic() + FREE_WAIT_S
        free = int(ray.available_resources().get(unit, 0))
        while free < want and time.monotonic() < until:
            time.sleep(0.1)
            free = int(ray.available_resources().get(unit, 0))
        if actors is not None and actors > free:
            raise WorkerError(
                "startup", f"--workers {actors}: the Ray cluster has {free} {unit}s free"
            )
        count = actors or free
        if count < 1:
            raise WorkerError("startup", "the Ray cluster has no free CPU or GPU for an actor")
        self.actor_class = ray.remote(max_restarts=0, max_task_retries=0)(RenderActor)
        self.slots: list[_Slot] = []
        for _ in range(count):
            self.slots.append(self._start_actor())
        self.lost: list[str] = []  # nodes whose actor died under a job

    # -- actors ---------------------------------------------------------------------------

    def _start_actor(self) -> _Slot:
        options = {"num_gpus": 1, "num_cpus": 0} if self.gpus else {"num_cpus": 1}
        actor = self.actor_class.options(**options).remote(self.config, bool(self.gpus))
        try:
            info = self.ray.get(actor.describe.remote(), timeout=self.start_timeout)
        except Exception as exc:
            self.ray.kill(actor)
            raise WorkerError("startup", f"a Ray render actor did not start: {exc}") from None
        return _Slot(actor, info)

    def _replace(self, slot: _Slot) -> _Slot | None:
        self.ray.kill(slot.actor, no_restart=True)
        try:
            return self._start_actor()
        except WorkerError:
            return None  # no room left on the cluster: the batch goes on with fewer actors

    def describe(self) -> dict[str, Any]:
        nodes: dict[str, list[str]] = {}
        for slot in self.slots:
            nodes.setdefault(slot.info["node"], [])
            if slot.info["renderer"] not in nodes[slot.info["node"]]:
                nodes[slot.info["node"]].append(slot.info["renderer"])
        return {"backend": self.name, "workers": len(self.slots), "gpus": self.gpus, "nodes": nodes}

    # -- jobs -----------------------------------------------------------------------------

    def run(self, jobs: list[Job], progress: Progress | None = None) -> list[Result]:
        ray = self.ray
        pending = list(reversed(jobs))  # pop() from the end: the batch's order
        retried: dict[int, list[str]] = {}
        inflight: dict[Any, tuple[_Slot, Job, float]] = {}
        idle = list(self.slots)
        results: list[Result] = []

        def finish(result: Result) -> None:
            result.retried_on = retried.get(result.index, [])
            results.append(result)
            if progress is not None:
                progress.update(result.ok, result.label, bool(result.retried_on))

        while pending or inflight:
            while idle and pending:
                slot, job = idle.pop(), pending.pop()
                inflight[slot.actor.run.remote(job.request)] = (slot, job, time.perf_counter())
            if not inflight:  # every actor is gone
                for job in reversed(pending):
                    finish(failed(job, WorkerError("startup", "no Ray render actor is left")))
                break
            now = time.perf_counter()
            soonest = min(s + (j.deadline or self.deadline) for _, j, s in inflight.values())
            ready, _ = ray.wait(list(inflight), num_returns=1, timeout=max(soonest - now, 0.005))
            rest = [ref for ref in inflight if ref not in ready]
            if ready and rest:  # everything else that is done too: a reply ready is never late
                more, _ = ray.wait(rest, num_returns=len(rest), timeout=0)
                ready = [*ready, *more]
            for ref in ready:
                slot, job, started = inflight.pop(ref)
                where = {"node": slot.info["node"], "renderer": slot.info["renderer"]}
                try:
                    reply = ray.get(ref)
                except ray.exceptions.RayActorError:
                    # The actor (or its node) died under the job: renders are pure, so the job
                    # goes to a fresh actor, placed wherever Ray finds room.
                    retried.setdefault(job.index, []).append(slot.info["node"])
                    self.lost.append(slot.info["node"])
                    new = self._replace(slot)
                    self._swap(slot, new)
                    if new is not None:
                        idle.append(new)
                    if len(retried[job.index]) < MAX_ATTEMPTS:
                        pending.append(job)
                    else:
                        crash = WorkerCrashed("crashed", "the job's Ray actor died every time")
                        finish(failed(job, crash, **where))
                    continue
                idle.append(slot)
                elapsed = time.perf_counter() - started
                if reply.get("ok"):
                    finish(
                        Result(job.index, job.label, 200, reply.get("png"), seconds=elapsed,
                               render_ms=reply.get("render_ms", 0.0), **where)
                    )  # fmt: skip
                else:
                    result = failed(job, reply_error(reply), **where)
                    result.seconds = elapsed
                    finish(result)
            now = time.perf_counter()
            for ref, (slot, job, started) in list(inflight.items()):
                limit = job.deadline or self.deadline
                if now - started <= limit:
                    continue
                if ray.wait([ref], num_returns=1, timeout=0)[0]:
                    continue  # it finished while an actor was being replaced: collect it next
                del inflight[ref]
                where = {"node": slot.info["node"], "renderer": slot.info["renderer"]}
                new = self._replace(slot)  # kill and replace, as the local pool does
                self._swap(slot, new)
                if new is not None:
                    idle.append(new)
                timeout = WorkerTimeout(
                    "timeout",
                    f"the render took longer than the {limit:g} s deadline (a runaway "
                    "shader?); the Ray actor was stopped and replaced",
                )
                result = failed(job, timeout, **where)
                result.seconds = now - started
                finish(result)
        return sorted(results, key=lambda r: r.index)

    def _swap(self, old: _Slot, new: _Slot | None) -> None:
        self.slots = [s for s in self.slots if s is not old] + ([new] if new else [])

    def close(self) -> None:
        for slot in self.slots:
            self.ray.kill(slot.actor, no_restart=True)
        self.slots = []
        if self.owns_ray:
            self.ray.shutdown()
