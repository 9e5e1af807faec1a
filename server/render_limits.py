"""The limits of a render that the preset model cannot know, each defined once: the server's
settings (TOONLAB_MAX_SIZE), the OS (a file name's length), the targets a preset has, and the
latest time a render may ask for. The REST routes, the stream, the contact sheet, the CLI and
the batch layer all check against these; a refusal is a domain error (server/failures.py) that
the API alone turns into an HTTP answer.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .failures import Unrenderable, problem
from .targets import available_targets

if TYPE_CHECKING:
    from .config import Settings
    from .preset import Preset

# The latest time (seconds) a render, a stream state, a sheet or an animation frame may ask for.
MAX_TIME_S = 1e6
TIME_RANGE_TEXT = f"0..{MAX_TIME_S:.0e}".replace("e+0", "e")  # "0..1e6", as messages say it
# The longest file name the OS takes (NAME_MAX): a longer one can name no file.
MAX_FILE_NAME_BYTES = 255


def check_renderable(preset: Preset, target: str, settings: Settings) -> None:
    """Limits the model cannot know (server settings, the OS) and the target name.

    Raises Unrenderable, whose errors are validation errors located as in a REST request: the
    API answers it in the one error shape, the stream sends the list as it is."""
    if max(preset.size) > settings.max_size:
        msg = f"width and height must be at most {settings.max_size} (TOONLAB_MAX_SIZE)"
        raise Unrenderable([problem(["body", "size"], msg)])
    kind, _, name = preset.scene.mesh.source.partition(":")
    if kind == "file" and len(name.encode()) > MAX_FILE_NAME_BYTES:
        msg = f"a mesh file name is at most {MAX_FILE_NAME_BYTES} bytes long"
        raise Unrenderable([problem(["body", "scene", "mesh", "source"], msg)])
    known = available_targets(preset)
    if target not in known:
        msg = f"unknown target {target!r}; this preset has: {', '.join(known)}"
        raise Unrenderable([problem(["query", "target"], msg)])
