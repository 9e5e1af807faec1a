"""Presets as JSON files in one folder: validated names, atomic saves, nothing outside reachable."""

from __future__ import annotations

import json
import re
from pathlib import Path

from .atomic import fsync_dir, write_atomic
from .preset import NAME_RE, Preset


class PresetNameError(ValueError):
    pass


class PresetStore:
    def __init__(self, folder: Path) -> None:
        self.folder = folder

    def path(self, name: str) -> Path:
        """The file of a preset name; the name alone decides it (no separators, no '..')."""
        if not isinstance(name, str) or not NAME_RE.match(name):
            raise PresetNameError(
                f"invalid preset name {name!r}: use 1-64 letters, digits, '_' or '-', "
                "starting with a letter or digit"
            )
        path = self.folder / f"{name}.json"
        # Belt and braces: the pattern already excludes separators and dots.
        if path.resolve().parent != self.folder.resolve():
            raise PresetNameError(f"invalid preset name {name!r}")
        return path

    def names(self) -> list[str]:
        if not self.folder.is_dir():
            return []
        return sorted(
            p.stem for p in self.folder.glob("*.json") if p.is_file() and NAME_RE.match(p.stem)
        )

    def exists(self, name: str) -> bool:
        return self.path(name).is_file()

    def load(self, name: str) -> Preset:
        """Raises FileNotFoundError, or pydantic's ValidationError for a broken file."""
        text = self.path(name).read_text(encoding="utf-8")
        return Preset.model_validate_json(text)

    def load_all(self) -> tuple[list[Preset], dict[str, str]]:
        """Every preset that loads, and the reason for each one that does not."""
        good, bad = [], {}
        for name in self.names():
            try:
                good.append(self.load(name))
            except Exception as exc:  # a broken file must not hide the others
                bad[name] = str(exc).splitlines()[0]
        return good, bad

    def save(self, preset: Preset) -> bool:
        """Write atomically (see server/atomic.py); True if the preset is new."""
        path = self.path(preset.name)
        created = not path.exists()
        write_atomic(path, dumps(preset.model_dump(mode="json")).encode("utf-8"))
        return created

    def delete(self, name: str) -> None:
        self.path(name).unlink()  # FileNotFoundError when absent
        fsync_dir(self.folder)


SCALAR_LIST_RE = re.compile(r"\[\s+([^\[\]{}]*?)\s+\]")


def dumps(data: object) -> str:
    """Indented JSON with short lists of numbers or strings kept on one line."""
    text = json.dumps(data, indent=2, ensure_ascii=False)
    return SCALAR_LIST_RE.sub(lambda m: "[" + re.sub(r",\s+", ", ", m.group(1)) + "]", text) + "\n"
