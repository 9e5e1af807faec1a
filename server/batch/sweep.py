"""Sweeps: one or two axes over a preset, each a JSON path and its values, and the cells.

An axis is a numeric range (``material.params.threshold=0.3:0.7:9``: FROM, TO, STEPS, ends
included), a list of values (``PATH=[v1, v2, ...]``, any JSON), or a list of whole technique
entries (``edges=@file.json``: each cell's ``edges`` becomes ``[entry]``; at ``material`` the
entry replaces the material). The first axis runs along the sheet's columns, the second down
its rows. Paths are checked against the preset with its defaults filled in, so a parameter the
file leaves out can be swept; every cell is validated before anything renders.
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError

from ..preset import Preset, clean_errors

MAX_AXES = 2


class SweepError(ValueError):
    """Bad sweep input; ``loc`` names the axis field (e.g. ['params', 0, 'path'])."""

    def __init__(self, loc: list[str | int], msg: str) -> None:
        super().__init__(msg)
        self.loc = loc
        self.msg = msg

    def as_errors(self, prefix: list[str | int] = ()) -> list[dict[str, Any]]:
        return [{"loc": [*prefix, *self.loc], "msg": self.msg, "type": "value_error"}]


@dataclass
class Axis:
    path: str
    values: list[Any]
    labels: list[str]
    entries: bool = False  # whole technique entries, not values


@dataclass
class Cell:
    index: int
    row: int
    col: int
    values: dict[str, Any]  # path -> the value set in this cell
    labels: list[str]  # the column's label, then the row's
    preset: dict[str, Any]  # the validated preset, as JSON


def _steps(path: str) -> list[str | int]:
    return [int(p) if p.isdigit() else p for p in path.split(".")] if path else []


def resolve(doc: Any, path: str, loc: list[str | int]) -> Any:
    """The value at a dotted path (list items by index); a SweepError names the first bad step."""
    node = doc
    walked: list[str] = []
    for step in _steps(path):
        in_dict = isinstance(node, dict) and isinstance(step, str) and step in node
        in_list = isinstance(node, list) and isinstance(step, int) and step < len(node)
        if in_dict or in_list:
            node = node[step]
        else:
            where = ".".join(walked) or "the preset"
            if isinstance(node, dict):
                known = ", ".join(sorted(node)) or "nothing"
                msg = f"{path}: {where} has no {step!r} (it has: {known})"
            elif isinstance(node, list):
                msg = f"{path}: {where} has {len(node)} items, no item {step}"
            else:
                msg = f"{path}: {where} is a value, not an object"
            raise SweepError(loc, msg)
        walked.append(str(step))
    if not walked:
        raise SweepError(loc, "the path is empty")
    return node


def set_path(doc: dict[str, Any], path: str, value: Any) -> None:
    *head, last = _steps(path)
    node: Any = doc
    for step in head:
        node = node[step]
    node[last] = value


def _label(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, str):
        return value
    return json.dumps(value, separators=(",", ":"))


def numeric_range(start: float, stop: float, steps: int, loc: list[str | int]) -> list[float]:
    if not 1 <= steps <= 1000:
        raise SweepError(loc, f"STEPS must be within 1..1000, not {steps}")
    if steps == 1:
        return [start]
    return [round(start + (stop - start) * i / (steps - 1), 10) for i in range(steps)]


def value_axis(doc: dict[str, Any], path: str, values: list[Any], loc: list[str | int]) -> Axis:
    current = resolve(doc, path, [*loc, "path"])
    if not values:
        raise SweepError([*loc, "values"], "give at least one value")
    if isinstance(current, int) and not isinstance(current, bool):
        # An integer parameter swept by a range stays integral where the range is.
        values = [int(v) if isinstance(v, float) and v.is_integer() else v for v in values]
    return Axis(path, values, [_label(v) for v in values])


def range_axis(
    doc: dict[str, Any], path: str, start: float, stop: float, steps: int, loc: list[str | int]
) -> Axis:
    current = resolve(doc, path, [*loc, "path"])
    if isinstance(current, bool) or not isinstance(current, int | float):
        kind = type(current).__name__
        raise SweepError([*loc, "path"], f"{path} is a {kind}, not a number: give a list")
    return value_axis(doc, path, numeric_range(start, stop, steps, [*loc, "range"]), loc)


def entries_axis(doc: dict[str, Any], path: str, entries: list[Any], loc: list[str | int]) -> Axis:
    current = resolve(doc, path, [*loc, "path"])
    if not entries or not all(isinstance(e, dict) and "technique" in e for e in entries):
        raise SweepError([*loc, "entries"], "a list of entries, each with a 'technique'")
    values, labels, seen = [], [], {}
    for entry in entries:
        entry = dict(entry)
        label = str(entry.pop("label", entry["technique"]))
        seen[label] = seen.get(label, 0) + 1
        labels.append(label if seen[label] == 1 else f"{label} #{seen[label]}")
        values.append([entry] if isinstance(current, list) else entry)
    return Axis(path, values, labels, entries=True)


def parse_cli_axis(doc: dict[str, Any], text: str, index: int, entries: bool = False) -> Axis:
    """``PATH=FROM:TO:STEPS``, ``PATH=[v1,...]``, or (entries) ``PATH=@file.json|[...]``."""
    loc: list[str | int] = ["params", index]
    path, sep, spec = text.partition("=")
    path = path.strip()
    if not sep or not path:
        raise SweepError(loc, f"{text!r}: write PATH=FROM:TO:STEPS or PATH=[v1,v2,...]")
    spec = spec.strip()
    if entries:
        if spec.startswith("@"):
            try:
                with open(spec[1:], encoding="utf-8") as f:
                    spec = f.read()
            except OSError as exc:
                raise SweepError([*loc, "entries"], f"cannot read {spec[1:]}: {exc}") from None
        return entries_axis(doc, path, _json_list(spec, [*loc, "entries"]), loc)
    if spec.startswith("["):
        return value_axis(doc, path, _json_list(spec, [*loc, "values"]), loc)
    parts = spec.split(":")
    try:
        start, stop, steps = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3:
            raise ValueError
    except (ValueError, IndexError):
        raise SweepError([*loc, "range"], f"{spec!r} is not FROM:TO:STEPS") from None
    return range_axis(doc, path, start, stop, steps, loc)


def _json_list(text: str, loc: list[str | int]) -> list[Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SweepError(loc, f"not JSON: {exc}") from None
    if not isinstance(value, list):
        raise SweepError(loc, "a JSON list")
    return value


def make_cells(doc: dict[str, Any], axes: list[Axis]) -> list[Cell]:
    """Every combination, row by row; each cell's preset validated (a SweepError names the
    axis, the value and the field the model refused)."""
    if not 1 <= len(axes) <= MAX_AXES:
        raise SweepError(["params"], f"one or two axes, not {len(axes)}")
    cols = axes[0]
    rows = axes[1] if len(axes) == 2 else Axis("", [None], [""])
    cells = []
    for r, row_value in enumerate(rows.values):
        for c, col_value in enumerate(cols.values):
            cell = copy.deepcopy(doc)
            values = {cols.path: col_value}
            set_path(cell, cols.path, copy.deepcopy(col_value))
            if rows.path:
                set_path(cell, rows.path, copy.deepcopy(row_value))
                values[rows.path] = row_value
            try:
                preset = Preset.model_validate(cell).model_dump(mode="json")
            except ValidationError as exc:
                first = clean_errors(list(exc.errors()))[0]
                field = ".".join(str(p) for p in first["loc"])
                # The axis whose path the refused field lies under (the columns' by default).
                on_rows = bool(rows.path) and field.startswith(rows.path)
                axis_index = 1 if on_rows and not field.startswith(cols.path) else 0
                label = (cols.labels[c], rows.labels[r])[axis_index]
                raise SweepError(
                    ["params", axis_index, "values"],
                    f"{label} at {axes[axis_index].path}: {field}: {first['msg']}",
                ) from None
            labels = [cols.labels[c]] + ([rows.labels[r]] if rows.path else [])
            cells.append(Cell(len(cells), r, c, values, labels, preset))
    return cells
