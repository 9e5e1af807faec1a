"""What the stream tests share: an app on its own copy of the shaders, a small state, and
reading frames and errors off the test client's WebSocket."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient

from server.config import REPO_ROOT
from server.render.png import decode_png

from .conftest import make_settings
from .helpers import ortho_sphere

ORIGIN = {"origin": "http://127.0.0.1:8000"}
# Absolute: the test client's websocket_connect ignores base_url (its default host is refused).
BASE = "ws://127.0.0.1:8000/api/stream"
URL = BASE + "?token=test-token"
# The stream's error frame: every answer that is not a frame has exactly these fields.
ERROR_FIELDS = {"type", "seq", "status", "detail"}


@contextmanager
def stream_app(tmp: Path) -> Iterator[TestClient]:
    """The app through its real worker, with shaders a test may edit."""
    from server.api.app import create_app

    shutil.copytree(REPO_ROOT / "shaders", tmp / "shaders")
    settings = make_settings(tmp, shaders_dir=tmp / "shaders")
    with TestClient(create_app(settings), base_url="http://127.0.0.1:8000") as c:
        yield c


def state(seq: int, threshold: float = 0.5, **extra) -> dict:
    preset = ortho_sphere({"threshold": threshold}, size=48).model_dump(mode="json")
    return {"type": "state", "seq": seq, "preset": preset, **extra}


def next_message(ws, kinds=("frame", "error")) -> dict:  # noqa: ANN001
    while True:
        message = json.loads(ws.receive_text())
        if message["type"] in kinds:
            return message


def receive_frame(ws) -> tuple[dict, np.ndarray]:  # noqa: ANN001
    meta = next_message(ws)
    assert meta["type"] == "frame", meta
    png = ws.receive_bytes()
    assert len(png) == meta["bytes"]
    return meta, decode_png(png)
