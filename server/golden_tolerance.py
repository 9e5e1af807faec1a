"""A preset's own regression tolerance: ``NAME.tolerance.json`` beside its golden,
``{"reason": ..., "tolerance": {field: value}}``, read here without numpy so that the web process
can serve it to the page's compare view (web/js/tolerance.js) and ``toonlab regress`` reads the
same file the same way (server/regress.py applies it with ``Tolerance.with_overrides``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

TOLERANCE_SUFFIX = ".tolerance.json"


def tolerance_path(golden_dir: Path, name: str) -> Path:
    return golden_dir / f"{name}{TOLERANCE_SUFFIX}"


class GoldenFolderError(ValueError):
    """A file of the golden folder that cannot be used; the message starts with its name."""


def read_golden_json(path: Path, label: str, **options: Any) -> Any:
    """A JSON file of the golden folder (``renderers.json``, a tolerance file); GoldenFolderError
    starting ``label:`` where it cannot be read (a folder there, not UTF-8, not JSON, nested past
    what the parser takes). ``options`` go to ``json.loads``."""
    try:
        return json.loads(path.read_text(encoding="utf-8"), **options)
    except OSError as exc:
        raise GoldenFolderError(f"{label}: cannot read it: {exc.strerror or exc}") from None
    except (ValueError, RecursionError) as exc:  # ValueError: not UTF-8, or not JSON
        raise GoldenFolderError(f"{label}: not JSON ({exc})") from None


def _not_a_number(word: str) -> float:
    raise ValueError(f"{word}: a tolerance is a finite number")


def read_preset_tolerance(golden_dir: Path, name: str) -> tuple[dict[str, Any], str] | None:
    """The preset's overrides and why it needs them; None when it has no file of its own;
    ValueError, naming the file, when the file is unusable (the values are checked where they
    are applied: ``Tolerance.with_overrides``)."""
    path = tolerance_path(golden_dir, name)
    if not path.exists():  # a folder there is an error, not "no tolerance"
        return None
    doc = read_golden_json(path, path.name, parse_constant=_not_a_number)
    if not isinstance(doc, dict) or not isinstance(doc.get("reason"), str) or not doc["reason"]:
        raise ValueError(f'{path.name}: needs a "reason" saying why this preset needs it')
    overrides = doc.get("tolerance")
    if not isinstance(overrides, dict) or not overrides:
        raise ValueError(f'{path.name}: needs a "tolerance" object of the values it changes')
    return overrides, doc["reason"]
