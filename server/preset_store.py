"""Presets as JSON files in one folder: validated names, atomic saves, nothing outside reachable.

A file that cannot be a preset (invalid JSON or preset, not UTF-8, a folder named NAME.json,
unreadable) is "broken": ``load`` raises pydantic's ValidationError for all of them alike, so
the API answers each with the same 409, and the listing names it under ``broken``. Messages
name presets, never the server's paths.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from pydantic import ValidationError
from pydantic_core import PydanticCustomError

from .atomic import fsync_dir, remove_stale_temps, write_atomic
from .preset import NAME_RE, Preset, json_path, plain_message


class PresetNameError(ValueError):
    pass


class PresetStore:
    def __init__(self, folder: Path) -> None:
        self.folder = folder
        # Temp files of saves killed before their rename (see server/atomic.py).
        remove_stale_temps(folder)

    def path(self, name: str) -> Path:
        """The file of a preset name; the name alone decides it (no separators, no '..')."""
        if not isinstance(name, str) or not NAME_RE.fullmatch(name):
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
        """Every NAME.json in the folder, files or not (a folder so named is listed as broken)."""
        if not self.folder.is_dir():
            return []
        return sorted(p.stem for p in self.folder.glob("*.json") if NAME_RE.fullmatch(p.stem))

    def exists(self, name: str) -> bool:
        return self.path(name).is_file()

    def load(self, name: str) -> Preset:
        """Raises FileNotFoundError, or pydantic's ValidationError for a broken file."""
        try:
            data = self.path(name).read_bytes()
        except FileNotFoundError:
            raise
        except IsADirectoryError:
            raise broken(f"{name}.json is a folder, not a file") from None
        except OSError as exc:
            raise broken(f"{name}.json cannot be read: {exc.strerror or 'OS error'}") from None
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise broken(
                f"{name}.json is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                f"{exc.start})"
            ) from None
        return Preset.model_validate_json(text)

    def load_all(self) -> tuple[list[Preset], dict[str, str]]:
        """Every preset that loads, and the reason for each one that does not."""
        good, bad = [], {}
        for name in self.names():
            try:
                good.append(self.load(name))
            except FileNotFoundError:
                continue  # deleted since it was listed
            except ValidationError as exc:
                bad[name] = reason(exc)
            except Exception as exc:  # a broken file must not hide the others
                bad[name] = f"cannot be loaded ({type(exc).__name__})"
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


def broken(message: str) -> ValidationError:
    """A file that is no preset at all, as the ValidationError a bad preset file gives."""
    return ValidationError.from_exception_data(
        "Preset",
        [{"type": PydanticCustomError("broken_file", message), "loc": (), "input": None}],
    )


def reason(exc: ValidationError) -> str:
    """The first problem of a broken file in one line: where (its JSON path) and what."""
    errors = exc.errors(include_url=False, include_input=False)
    if not errors:  # pragma: no cover - pydantic always reports at least one
        return "does not validate"
    first = errors[0]
    where = ".".join(str(part) for part in json_path(first["loc"]))
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    msg = plain_message(first["msg"])
    return f"{where}: {msg}{more}" if where else f"{msg}{more}"


SCALAR_LIST_RE = re.compile(r"\[\s+([^\[\]{}]*?)\s+\]")


def dumps(data: object) -> str:
    """Indented JSON with short lists of numbers or strings kept on one line."""
    text = json.dumps(data, indent=2, ensure_ascii=False)
    return SCALAR_LIST_RE.sub(lambda m: "[" + re.sub(r",\s+", ", ", m.group(1)) + "]", text) + "\n"
