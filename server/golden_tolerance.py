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


def _not_a_number(word: str) -> float:
    raise ValueError(f"{word}: a tolerance is a finite number")


def read_preset_tolerance(golden_dir: Path, name: str) -> tuple[dict[str, Any], str] | None:
    """The preset's overrides and why it needs them; None when it has no file of its own;
    ValueError, naming the file, when the file is unusable (the values are checked where they
    are applied: ``Tolerance.with_overrides``)."""
    path = tolerance_path(golden_dir, name)
    if not path.exists():  # a folder there is an error, not "no tolerance"
        return None
    try:
        doc = json.loads(path.read_text(encoding="utf-8"), parse_constant=_not_a_number)
    except OSError as exc:
        raise ValueError(f"{path.name}: cannot read it: {exc.strerror or exc}") from None
    except (ValueError, RecursionError) as exc:  # not UTF-8, not JSON, nested past the parser
        raise ValueError(f"{path.name}: not JSON ({exc})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("reason"), str) or not doc["reason"]:
        raise ValueError(f'{path.name}: needs a "reason" saying why this preset needs it')
    overrides = doc.get("tolerance")
    if not isinstance(overrides, dict) or not overrides:
        raise ValueError(f'{path.name}: needs a "tolerance" object of the values it changes')
    return overrides, doc["reason"]
