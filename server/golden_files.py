"""Where goldens live: one PNG per preset, named after it, in the golden folder
(``TOONLAB_GOLDEN_DIR``, tests/golden), and ``renderers.json`` naming the renderer that made
each. The web process serves goldens by this naming without loading the comparison
(``regress.py``: numpy, Pillow)."""

from __future__ import annotations

from pathlib import Path

RENDERERS_FILE = "renderers.json"


def golden_path(golden_dir: Path, name: str) -> Path:
    return golden_dir / f"{name}.png"
