"""Render presets each on a fresh renderer (a new GL context, new caches), PNGs into a folder:
``python -m tests.fresh_renders OUT NAME...``, run in a process of its own by
tests/test_order_independence.py (a process with no other context to disturb)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from server.config import REPO_ROOT
from server.pipeline import build_graph
from server.preset import Preset
from server.render.gl_context import create_context
from server.render.png import encode_frame
from server.render.renderer import Renderer


def main(out: Path, names: list[str]) -> None:
    for name in names:
        path = REPO_ROOT / "presets" / f"{name}.json"
        preset = Preset.model_validate(json.loads(path.read_text()))
        ctx = create_context()
        renderer = Renderer(
            ctx,
            REPO_ROOT / "shaders",
            REPO_ROOT / "meshes",
            out / "uploads",
            textures_dir=REPO_ROOT / "textures",
            planner=build_graph,
        )
        (out / f"{name}.png").write_bytes(encode_frame(renderer.render(preset).pixels))
        renderer.cache.release()
        renderer.pool.clear()
        ctx.release()


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2:])
