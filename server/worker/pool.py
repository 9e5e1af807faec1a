"""Starting, calling, killing and replacing render workers (no GL in this module).

One active worker serves jobs one at a time; a spare is kept ready so that a worker killed for a
runaway shader is replaced at once. The spare is dormant: forked, its imports done, but no GL
context until it takes over (a context is most of a worker's memory; making one takes tens of
milliseconds, bench/README.md). Workers are forked by the fork server (fork_server.py).
Used synchronously by the CLI (``call``) and by the web app from its event loop
(``call_async``): the reply awaited on the active worker's pipe (``loop.add_reader``), or
``call`` in a thread where the pool is busy, has no worker yet, or the job carries megabytes.

Starting: ``launch`` starts the first worker in the background and has it render a warm-up job
(the page's default preset: its programs compiled, its mesh loaded), so that ``toonlab serve``
does this while the web process imports; ``start`` waits for it. The spare is started only
once the active worker has answered a job (or after ``SPARE_DELAY_S``), so that making it does
not take the CPU from the first frame.
"""

from __future__ import annotations

import asyncio
import os
import threading
from multiprocessing.connection import Connection
from typing import TYPE_CHECKING, Any

from .entry import worker_entry
from .fork_server import CONTEXT
from .protocol import (
    RAW_KEYS,
    WorkerConfig,
    WorkerCrashed,
    WorkerError,
    WorkerTimeout,
    raw_keys,
    recv_message,
    send_message,
    warm_job,
)

if TYPE_CHECKING:
    from ..config import Settings

# Longest the spare waits for the active worker's first answer before it is made anyway.
SPARE_DELAY_S = 1.0


DIED_BEFORE = "the render worker died before the job"


def died_during(code: int | None) -> str:
    return f"the render worker died during the job (exit code {code})"


def answered(reply: dict[str, Any]) -> dict[str, Any]:
    """A worker's reply, or the WorkerError it reports."""
    if not reply.get("ok"):
        raise WorkerError(reply.get("kind", "internal"), reply.get("detail"))
    return reply


def timeout_message(deadline: float) -> str:
    return (
        f"the render took longer than the {deadline:g} s deadline (a runaway shader?); "
        "the render worker was stopped and replaced"
    )


async def readable(conn: Connection, timeout: float) -> bool:
    """Whether ``conn`` has something to read (or is closed) within ``timeout`` seconds,
    awaited in the event loop."""
    if conn.poll(0):
        return True
    loop = asyncio.get_running_loop()
    ready = loop.create_future()

    def wake() -> None:
        if not ready.done():
            ready.set_result(None)

    fd = conn.fileno()
    loop.add_reader(fd, wake)
    try:
        await asyncio.wait_for(ready, timeout)
        return True
    except TimeoutError:
        return False
    finally:
        loop.remove_reader(fd)


class WorkerHandle:
    """One worker process and the parent's end of its pipe."""

    def __init__(self, config: WorkerConfig, start_timeout: float, dormant: bool = False) -> None:
        parent, child = CONTEXT.Pipe(duplex=True)
        self.conn: Connection = parent
        self.start_timeout = start_timeout
        self.process = CONTEXT.Process(
            target=worker_entry,
            args=(child, config, dict(os.environ), dormant),
            name="toonlab-render",
            daemon=True,
        )
        self.process.start()
        child.close()
        self.gl: dict[str, Any] = {}
        hello = self._hello()
        self.pid: int = hello["pid"]
        self.dormant = bool(hello.get("dormant"))
        if not self.dormant:
            self.gl = hello["gl"]

    def _hello(self) -> dict[str, Any]:
        """The worker's first word: ready (with its GL), dormant, or why it could not start."""
        try:
            if not self.conn.poll(self.start_timeout):
                self.kill()
                raise WorkerError(
                    "startup", f"render worker did not start in {self.start_timeout:.0f} s"
                )
            hello = self.conn.recv()
        except (EOFError, OSError):
            self.kill()
            raise WorkerError("startup", "render worker exited while starting") from None
        if not hello.get("ok"):
            self.kill()
            raise WorkerError("startup", hello.get("detail"))
        return hello

    def wake(self) -> None:
        """A dormant worker makes its GL context and render core now (raises WorkerError)."""
        if not self.dormant:
            return
        try:
            self.conn.send({"op": "wake"})
        except (OSError, EOFError, BrokenPipeError):
            self.kill()
            raise WorkerError("startup", "the spare render worker died before it woke") from None
        self.gl = self._hello()["gl"]
        self.dormant = False

    def alive(self) -> bool:
        return self.process.is_alive()

    def call(self, job: dict[str, Any], deadline: float) -> dict[str, Any]:
        try:
            send_message(self.conn, job)
            ready = self.conn.poll(deadline)
        except (OSError, EOFError, BrokenPipeError):
            raise WorkerCrashed("crashed", DIED_BEFORE) from None
        if not ready:
            self.kill()
            raise WorkerTimeout("timeout", timeout_message(deadline))
        try:
            return recv_message(self.conn)
        except (EOFError, OSError):
            code = self.process.exitcode
            self.kill()
            raise WorkerCrashed("crashed", died_during(code)) from None

    async def call_async(self, job: dict[str, Any], deadline: float) -> dict[str, Any]:
        """``call`` awaited on the pipe: the job is written from the event loop (a job is a
        preset, a few KiB: the pipe takes it whole; the pool sends one with raw bytes from a
        thread), the reply's first message read once the pipe is readable; a large payload
        after it (RAW_KEYS: a big PNG) is read in a thread, so that the loop never copies
        megabytes."""
        try:
            send_message(self.conn, job)
        except (OSError, EOFError, BrokenPipeError):
            raise WorkerCrashed("crashed", DIED_BEFORE) from None
        if not await readable(self.conn, deadline):
            await asyncio.to_thread(self.kill)  # it waits for the process: not on the loop
            raise WorkerTimeout("timeout", timeout_message(deadline))
        try:
            message = self.conn.recv()
            raw = message.pop(RAW_KEYS, ())
            if raw:
                payloads = await asyncio.to_thread(lambda: [self.conn.recv_bytes() for _ in raw])
                message.update(zip(raw, payloads, strict=True))
            return message
        except (EOFError, OSError):
            code = self.process.exitcode
            await asyncio.to_thread(self.kill)
            raise WorkerCrashed("crashed", died_during(code)) from None

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(timeout=5)
        self.conn.close()


class WorkerPool:
    """A thread-safe front for one active worker plus a warm spare."""

    def __init__(
        self,
        config: WorkerConfig,
        deadline: float = 5.0,
        start_timeout: float = 60.0,
        keep_spare: bool = True,
        warm_job: dict[str, Any] | None = None,
    ) -> None:
        self.config = config
        self.deadline = deadline
        self.start_timeout = start_timeout
        self.keep_spare = keep_spare
        self.warm_job = warm_job  # run once by the first worker, its answer dropped
        self._lock = threading.Lock()
        self._spare_lock = threading.Lock()
        self._active: WorkerHandle | None = None
        self._spare: WorkerHandle | None = None
        self._spare_thread: threading.Thread | None = None
        self._launch_thread: threading.Thread | None = None
        self._launched: WorkerHandle | None = None
        self._launch_lock = threading.Lock()  # _launched between the launch thread and close
        # Set when the active worker has answered a job (or is gone, or the pool closes): the
        # spare may be made now without slowing that worker's first frame.
        self._answered = threading.Event()
        self.replacements = 0
        self.closed = False

    # -- lifecycle ------------------------------------------------------------------------

    def launch(self) -> None:
        """Start the first worker and its warm-up job in the background; ``start`` (or the
        first job) waits for them. Does nothing once a worker is active."""
        with self._lock:
            if self._active is None and self._launch_thread is None:
                self._launch_thread = threading.Thread(
                    target=self._launch, name="toonlab-launch", daemon=True
                )
                self._launch_thread.start()

    def start(self) -> None:
        with self._lock:
            self._ensure_active()

    def close(self) -> None:
        self.closed = True
        self._answered.set()
        with self._lock:
            if self._launch_thread is not None:  # a start, then at most the warm job's deadline
                self._launch_thread.join(timeout=self.start_timeout + self.deadline)
            if self._spare_thread is not None:
                self._spare_thread.join(timeout=self.start_timeout)
            with self._launch_lock:  # a launch that ends after this kills its own worker
                launched, self._launched = self._launched, None
            for handle in (self._active, self._spare, launched):
                if handle is not None:
                    handle.kill()
            self._active = self._spare = None

    @property
    def active_pid(self) -> int | None:
        return self._active.pid if self._active is not None else None

    @property
    def gl_info(self) -> dict[str, Any]:
        with self._lock:
            return self._ensure_active().gl

    # -- jobs -----------------------------------------------------------------------------

    def call(
        self, job: dict[str, Any], deadline: float | None = None, *, attempts: int = 2
    ) -> dict[str, Any]:
        """Run a job; raises WorkerTimeout, WorkerCrashed, or WorkerError for a failed job.
        ``attempts``: how many workers a job may crash before it is reported (call_async's
        retry after its own try has 1 left)."""
        if self.closed:
            raise WorkerError("closed", "the render service is shutting down")
        limit = self.deadline if deadline is None else deadline
        with self._lock:
            for attempt in range(1, attempts + 1):
                worker = self._ensure_active()
                try:
                    reply = worker.call(job, limit)
                    self._answered.set()
                    break
                except WorkerTimeout:
                    self._discard_active()
                    raise
                except WorkerCrashed:
                    self._discard_active()
                    # Renders are pure: a job whose worker was killed from outside is retried
                    # once on a fresh worker; a job that kills two workers is reported.
                    if attempt == attempts:
                        raise
        return answered(reply)

    async def call_async(
        self, job: dict[str, Any], deadline: float | None = None
    ) -> dict[str, Any]:
        """``call`` for the event loop. Where the active worker is up and the pool is free, the
        job goes down its pipe from here and the reply is awaited on the pipe itself
        (``loop.add_reader``): no thread, so two thread wake-ups less per job (~0.3 ms of each
        frame on this machine, bench/README.md). Anything else (no worker yet, the pool busy in
        a thread, a crash) takes ``call``'s way, in a thread. A caller cancelled meanwhile does
        not cut the exchange short: it runs to its reply, as a thread would."""
        return await asyncio.shield(asyncio.ensure_future(self._call_on_loop(job, deadline)))

    async def _call_on_loop(self, job: dict[str, Any], deadline: float | None) -> dict[str, Any]:
        if self.closed:
            raise WorkerError("closed", "the render service is shutting down")
        limit = self.deadline if deadline is None else deadline
        worker = self._active
        # A job carrying megabytes (an uploaded mesh) is written as the worker reads it: in a
        # thread, not the loop.
        if worker is None or raw_keys(job) or not self._lock.acquire(blocking=False):
            return await asyncio.to_thread(self.call, job, deadline)
        attempts = 2  # left for call(): both where this worker was gone before the job
        try:
            if worker is not self._active or not worker.alive():
                reply = None
            else:
                reply = await worker.call_async(job, limit)
        except WorkerTimeout:
            self._discard_active()
            raise
        except WorkerCrashed:
            self._discard_active()
            reply, attempts = None, 1
        finally:
            self._lock.release()
        if reply is None:  # as call() does after a crash: once more, on a fresh worker
            return await asyncio.to_thread(self.call, job, deadline, attempts=attempts)
        self._answered.set()
        return answered(reply)

    # -- internals (called with self._lock held) ------------------------------------------

    def _ensure_active(self) -> WorkerHandle:
        if self._active is not None and not self._active.alive():
            self._discard_active()
        if self._active is None:
            self._active = (
                self._take_launched()
                or self._take_spare()
                or WorkerHandle(self.config, self.start_timeout)
            )
            self._answered.clear()
            self._start_spare()
        return self._active

    def _discard_active(self) -> None:
        if self._active is not None:
            self._active.kill()
            self._active = None
            self.replacements += 1
            self._answered.set()  # its replacement is needed now: make the spare at once

    def _launch(self) -> None:
        """The launch thread: the first worker, then its warm-up job."""
        try:
            handle = WorkerHandle(self.config, self.start_timeout)
        except WorkerError:
            return  # start() tries again in the foreground and reports what fails
        if self.warm_job is not None and not self.closed:
            try:
                handle.call(self.warm_job, self.deadline)  # a failed job is still a warm worker
            except WorkerError:  # past the deadline or crashed: that worker is gone
                handle.kill()
                return
        with self._launch_lock:
            if self.closed:  # close() has run or is running: nobody will take this worker
                handle.kill()
                return
            self._launched = handle

    def _take_launched(self) -> WorkerHandle | None:
        if self._launch_thread is None:
            return None
        self._launch_thread.join()  # bounded: the start timeout, then the job's deadline
        handle, self._launched, self._launch_thread = self._launched, None, None
        if handle is not None and not handle.alive():
            handle.kill()
            return None
        return handle

    def _take_spare(self) -> WorkerHandle | None:
        if self._spare_thread is not None:
            self._spare_thread.join(timeout=self.start_timeout)
        with self._spare_lock:
            spare, self._spare = self._spare, None
        if spare is not None and not spare.alive():
            spare.kill()
            return None
        if spare is not None:
            try:
                spare.wake()
            except WorkerError:
                return None
        return spare

    def _start_spare(self) -> None:
        if not self.keep_spare or self.closed:
            return

        def run() -> None:
            self._answered.wait(SPARE_DELAY_S)  # the active worker's first job goes first
            if self.closed:
                return
            try:
                handle = WorkerHandle(self.config, self.start_timeout, dormant=True)
            except WorkerError:
                return
            with self._spare_lock:
                if self._spare is None and not self.closed:
                    self._spare = handle
                    return
            handle.kill()

        self._spare_thread = threading.Thread(target=run, name="toonlab-spare", daemon=True)
        self._spare_thread.start()


def server_pool(settings: Settings) -> WorkerPool:
    """The pool ``toonlab serve`` (and the app) runs: the settings' deadline and start timeout,
    a spare, and the warm-up render of ``settings.warm_preset``."""
    return WorkerPool(
        WorkerConfig.from_settings(settings),
        deadline=settings.job_deadline_s,
        start_timeout=settings.worker_start_timeout_s,
        warm_job=warm_job(settings),
    )
