"""Small helpers shared by the tests."""

from __future__ import annotations

import asyncio
import itertools
import json
import subprocess
import sys
import time
from collections.abc import Callable, Coroutine
from concurrent.futures import ThreadPoolExecutor
from typing import Any, TypeVar

from server.config import REPO_ROOT
from server.preset import Preset

T = TypeVar("T")

TOKEN = {"X-Toonlab-Token": "test-token"}


def switch_combinations(tech: Any) -> list:
    """Every combination of a technique's enum and boolean parameters that its model takes
    (the others at their defaults), as parameter models."""
    options = {}
    for key, prop in tech.params.model_json_schema()["properties"].items():
        if "enum" in prop:
            options[key] = prop["enum"]
        elif prop.get("type") == "boolean":
            options[key] = [True, False]
    out = []
    for combo in itertools.product(*options.values()):
        try:
            out.append(tech.params.model_validate(dict(zip(options, combo, strict=True))))
        except ValueError:  # a combination the model itself refuses
            continue
    return out


def preset(**changes: Any) -> Preset:
    """A default preset with nested changes, e.g. preset(material={...}, size=[64, 64])."""
    return Preset.model_validate({"size": [64, 64], **changes})


def ortho_sphere(
    params: dict[str, Any],
    size: int = 128,
    light=(0.3, 0.5, 0.81),
    technique: str = "cel",
    **scene: Any,
) -> Preset:
    """A unit sphere seen by an orthographic camera down -Z: at pixel (x, y) the normal is
    known analytically, which the equation tests use."""
    return Preset.model_validate(
        {
            "name": "ortho-sphere",
            "size": [size, size],
            "scene": {
                "mesh": {"source": "builtin:sphere", "detail": 128},
                "camera": {
                    "type": "orthographic",
                    "eye": [0, 0, 5],
                    "target": [0, 0, 0],
                    "up": [0, 1, 0],
                    "height": 2.2,
                },
                "lights": [{"direction": list(light)}],
                "background": "#000000",
                **scene,
            },
            "material": {"technique": technique, "params": params},
        }
    )


def run_async(main: Callable[[], Coroutine[Any, Any, T]]) -> T:
    """asyncio.run(main()) in a thread of its own: Playwright's sync API keeps an event loop
    running on the main thread for the whole session once a browser test has run."""
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(lambda: asyncio.run(main())).result()


def wait_until(condition: Callable[[], bool], timeout: float = 10.0) -> bool:
    """Poll `condition` (state another thread changes) until it holds or `timeout` passes;
    returns its last value, for the test to assert."""
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        time.sleep(0.01)
    return condition()


def run_script(script: str, *args: str, timeout: float = 300) -> Any:
    """Run ``script`` in a fresh interpreter at the repository root (so that what it imports
    is all it has loaded) and answer the JSON its last line of output prints."""
    done = subprocess.run(
        [sys.executable, "-c", script, *args],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def threaded(
    call: Callable[..., dict[str, Any]],
) -> Callable[..., Coroutine[Any, Any, dict[str, Any]]]:
    """A blocking stand-in for a pool's ``call`` as its ``call_async``: run in a thread, as
    the pool runs ``call`` when its worker is busy elsewhere."""

    async def call_async(job: dict[str, Any], deadline: float | None = None) -> dict[str, Any]:
        return await asyncio.to_thread(call, job, deadline)

    return call_async


class CallsInAThread:
    """For a stand-in worker pool with only a blocking ``call``: the pool's ``call_async`` as
    a pool whose worker is busy elsewhere gives it (``call`` in a thread)."""

    async def call_async(
        self, job: dict[str, Any], deadline: float | None = None
    ) -> dict[str, Any]:
        return await threaded(self.call)(job, deadline)  # type: ignore[attr-defined]
