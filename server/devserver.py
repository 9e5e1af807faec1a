"""Run ``toonlab serve`` in a subprocess on a free port and wait until it answers: the one way
the browser tests and the benchmarks start a real server, and the Chromium they drive."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import httpx

from .config import ENV_PREFIX, REPO_ROOT

# Debian's Chromium (Playwright cannot download its own here), headless. Without the
# background-networking flags it keeps trying hosts this machine cannot reach.
CHROMIUM = os.environ.get("TOONLAB_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--no-first-run",
    "--disable-component-update",
    "--disable-sync",
]


@dataclass(frozen=True)
class DevServer:
    url: str
    port: int
    process: subprocess.Popen
    log: Path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def child_env(env: Mapping[str, str], root: Path = REPO_ROOT) -> dict[str, str]:
    """``env`` (TOONLAB_* settings) on top of this environment less its own TOONLAB_*
    variables, with ``root`` (a checkout) on the path."""
    full = {k: v for k, v in os.environ.items() if not k.upper().startswith(ENV_PREFIX)}
    full.update(PYTHONPATH=str(root), **env)
    return full


def wait_until_up(url: str, process: subprocess.Popen, timeout: float) -> None:
    """Until ``url``/healthz answers 200; RuntimeError when ``process`` exits or time is up."""
    deadline = time.monotonic() + timeout
    while True:
        if process.poll() is not None:
            raise RuntimeError(f"the server exited ({process.returncode})")
        try:
            if httpx.get(f"{url}/healthz", timeout=2).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        if time.monotonic() > deadline:
            raise RuntimeError("the server did not come up")
        time.sleep(0.25)


def launch(env: Mapping[str, str], log: Path, port: int) -> subprocess.Popen[bytes]:
    """Start ``toonlab serve`` on ``port`` with ``env`` (``child_env``), its output appended to
    ``log``."""
    full = child_env(env)
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("ab") as out:
        return subprocess.Popen(
            [sys.executable, "-m", "server.cli", "serve", "--port", str(port)],
            cwd=REPO_ROOT,
            env=full,
            stdout=out,
            stderr=subprocess.STDOUT,
        )


@contextmanager
def dev_server(
    env: Mapping[str, str], log: Path, start_timeout: float = 90.0
) -> Iterator[DevServer]:
    """The server with ``env`` (TOONLAB_* settings) on top of this environment less its own
    TOONLAB_* variables; its output goes to ``log``. Raises RuntimeError, with the log's tail,
    when it exits or does not answer /healthz in time; stops it on exit."""
    port = free_port()
    process = launch(env, log, port)
    url = f"http://127.0.0.1:{port}"
    try:
        try:
            wait_until_up(url, process, start_timeout)
        except RuntimeError as exc:
            raise RuntimeError(f"{exc}:\n{log.read_text()[-3000:]}") from None
        yield DevServer(url, port, process, log)
    finally:
        process.terminate()
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
