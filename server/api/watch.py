"""Hot reload: watch shaders/ and presets/ and tell every open page what changed."""

from __future__ import annotations

import asyncio
import logging
from pathlib import Path

from watchfiles import awatch

from .stream import StreamHub

log = logging.getLogger("toonlab.watch")


def _classify(path: Path, shaders: Path, presets: Path) -> tuple[str, str] | None:
    """('shader', 'cel/cel.frag') or ('preset', 'name'), or None for files we ignore."""
    if path.name.startswith(".") or path.suffix == ".tmp":
        return None  # editor swap files and our own atomic-save temp files
    try:
        return "shader", path.relative_to(shaders).as_posix()
    except ValueError:
        pass
    if path.suffix == ".json" and path.parent == presets:
        return "preset", path.stem
    return None


async def watch_folders(hub: StreamHub, shaders: Path, presets: Path, stop: asyncio.Event) -> None:
    folders = [str(p) for p in (shaders, presets) if p.is_dir()]
    if not folders:
        return
    try:
        async for changes in awatch(*folders, stop_event=stop, debounce=150, step=50):
            seen: set[tuple[str, str]] = set()
            for _, raw in changes:
                item = _classify(Path(raw).resolve(), shaders.resolve(), presets.resolve())
                if item and item not in seen:
                    seen.add(item)
                    kind, name = item
                    await hub.broadcast(
                        {"type": "changed", "kind": kind, "path": name}, rerender=kind == "shader"
                    )
    except Exception:  # the page still works without hot reload
        log.exception("file watching stopped")
