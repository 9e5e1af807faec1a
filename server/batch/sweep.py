"""Sweeps: one or two axes over a preset, each a JSON path and its values, and the cells.

An axis is a numeric range (``material.params.threshold=0.3:0.7:9``: FROM, TO, STEPS, ends
included), a list of values (``PATH=[v1, v2, ...]``, any JSON), or a list of whole technique
entries (``edges=@file.json``: each cell's ``edges`` becomes ``[entry]``; at ``material`` the
entry replaces the material). The first axis runs along the sheet's columns, the second down
its rows. Paths are checked against the preset with its defaults filled in, so a parameter the
file leaves out can be swept.

Axes may overlap: one path may lie inside the other's (``post`` entries and
``post.0.params.radius``). The outer value is set first, the cell's defaults filled in, and the
inner path is then resolved in that cell, so each cell is what its two values make or a
SweepError naming the inner axis (never a KeyError mid-batch). Every cell is resolved and
validated before anything renders.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError

from ..preset import Preset, clean_errors

MAX_AXES = 2
MAX_BATCH_CELLS = 1024  # the command line's bound (a 32 x 32 sweep); the API has its own
# A label (an entry's 'label', or a value written as text) is drawn on the sheet and fitted to a
# cell: an explicit label longer than this is refused, a value's text is cut to it.
MAX_LABEL_CHARS = 200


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
        text = f"{value:g}"
    elif isinstance(value, str):
        text = value
    else:
        text = json.dumps(value, separators=(",", ":"))
    return text if len(text) <= MAX_LABEL_CHARS else text[: MAX_LABEL_CHARS - 1] + "…"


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
    for k, entry in enumerate(entries):
        entry = dict(entry)
        label = str(entry.pop("label", entry["technique"]))
        if len(label) > MAX_LABEL_CHARS:
            raise SweepError(
                [*loc, "entries", k, "label"],
                f"a label is at most {MAX_LABEL_CHARS} characters, not {len(label)}",
            )
        seen[label] = seen.get(label, 0) + 1
        labels.append(label if seen[label] == 1 else f"{label} #{seen[label]}")
        values.append([entry] if isinstance(current, list) else entry)
    return Axis(path, values, labels, entries=True)


@dataclass(frozen=True)
class AxisSpec:
    """An axis before it is checked against the preset: its path, and how to build it from the
    document its path is resolved in (the preset, or a cell where an outer axis is set)."""

    path: str
    count: int  # how many values it will have
    build: Callable[[dict[str, Any]], Axis]


def cli_axis_spec(text: str, index: int, entries: bool = False) -> AxisSpec:
    """``PATH=FROM:TO:STEPS``, ``PATH=[v1,...]``, or (entries) ``PATH=@file.json|[...]``;
    the syntax is checked here, the path when the axis is built."""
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
        items = _json_list(spec, [*loc, "entries"])
        return AxisSpec(path, len(items), lambda doc: entries_axis(doc, path, items, loc))
    if spec.startswith("["):
        values = _json_list(spec, [*loc, "values"])
        return AxisSpec(path, len(values), lambda doc: value_axis(doc, path, values, loc))
    parts = spec.split(":")
    try:
        start, stop, steps = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3 or not (math.isfinite(start) and math.isfinite(stop)):
            raise ValueError
    except (ValueError, IndexError):
        raise SweepError([*loc, "range"], f"{spec!r} is not FROM:TO:STEPS") from None
    return AxisSpec(path, steps, lambda doc: range_axis(doc, path, start, stop, steps, loc))


def parse_cli_axis(doc: dict[str, Any], text: str, index: int, entries: bool = False) -> Axis:
    """One CLI axis built against ``doc`` (see cli_axis_spec; two axes: build_axes)."""
    return cli_axis_spec(text, index, entries).build(doc)


def _json_list(text: str, loc: list[str | int]) -> list[Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SweepError(loc, f"not JSON: {exc}") from None
    if not isinstance(value, list):
        raise SweepError(loc, "a JSON list")
    return value


def _within(path: str, outer: str) -> bool:
    """Whether ``path`` is ``outer`` or lies inside it (step by step, not by characters)."""
    steps, head = _steps(path), _steps(outer)
    return steps[: len(head)] == head


def build_axes(
    doc: dict[str, Any], specs: list[AxisSpec], max_cells: int | None = None
) -> list[Axis]:
    """The axes, each checked against the preset; an axis whose path lies inside the other's
    is checked in the cell the other's first value makes (its defaults filled in). More than
    ``max_cells`` cells are refused first, before anything is built."""
    if not 1 <= len(specs) <= MAX_AXES:
        raise SweepError(["params"], f"one or two axes, not {len(specs)}")
    _check_count(math.prod(s.count for s in specs), max_cells)
    if len(specs) == 2 and _steps(specs[0].path) == _steps(specs[1].path):
        raise SweepError(["params", 1, "path"], f"both axes set {specs[1].path}: sweep it once")
    axes: dict[int, Axis] = {}
    for i in _outer_first([s.path for s in specs]):
        outer = {j: 0 for j, a in axes.items() if _within(specs[i].path, a.path)}
        if not outer:
            axes[i] = specs[i].build(doc)
            continue
        context = _validated(_set_values(doc, axes, outer), axes, outer)
        try:
            axes[i] = specs[i].build(context)
        except SweepError as exc:
            raise SweepError(exc.loc, f"{_where(axes, outer)}: {exc.msg}") from None
    return [axes[i] for i in range(len(specs))]


def _outer_first(paths: list[str]) -> list[int]:
    """Axis indices in the order their values are set: a path before the paths inside it."""
    return sorted(range(len(paths)), key=lambda i: len(_steps(paths[i])))


def _where(axes: dict[int, Axis], picks: dict[int, int]) -> str:
    return ", ".join(f"with {axes[i].path} = {axes[i].labels[k]}" for i, k in picks.items())


def _set_values(
    doc: dict[str, Any], axes: dict[int, Axis], picks: dict[int, int]
) -> dict[str, Any]:
    """``doc`` with value ``picks[i]`` of each axis i set, outer paths first. Before a path
    inside an axis already set is resolved, the cell is validated, so that the defaults of
    an entry just set (``post.0.params.radius`` of a new blur) exist. Raises SweepError
    naming the axis whose path or value does not fit."""
    cell = copy.deepcopy(doc)
    done: dict[int, int] = {}
    for i in sorted(picks, key=lambda j: len(_steps(axes[j].path))):  # outer paths first
        axis, k = axes[i], picks[i]
        if any(_within(axis.path, axes[j].path) for j in done):
            cell = _validated(cell, axes, done)
            try:
                resolve(cell, axis.path, ["params", i, "path"])
            except SweepError as exc:
                raise SweepError(exc.loc, f"{_where(axes, done)}: {exc.msg}") from None
        set_path(cell, axis.path, copy.deepcopy(axis.values[k]))
        done[i] = k
    return cell


def _validated(
    cell: dict[str, Any], axes: dict[int, Axis], picks: dict[int, int]
) -> dict[str, Any]:
    """The cell as the model fills it in; a refusal names the axis whose path holds the
    refused field (the innermost such axis; the first axis by default)."""
    try:
        return Preset.model_validate(cell).model_dump(mode="json")
    except ValidationError as exc:
        first = clean_errors(list(exc.errors()))[0]
        field = ".".join(str(p) for p in first["loc"])
        holding = [i for i in picks if _within(field, axes[i].path)]
        i = max(holding, key=lambda j: len(_steps(axes[j].path))) if holding else min(picks)
        label = axes[i].labels[picks[i]]
        raise SweepError(
            ["params", i, "values"], f"{label} at {axes[i].path}: {field}: {first['msg']}"
        ) from None


def _check_count(count: int, max_cells: int | None) -> None:
    if max_cells is not None and count > max_cells:
        raise SweepError(["params"], f"{count} cells; at most {max_cells}")


def make_cells(doc: dict[str, Any], axes: list[Axis], max_cells: int | None = None) -> list[Cell]:
    """Every combination, row by row; each cell's preset resolved and validated (a SweepError
    names the axis, the value and the field the model refused). More than ``max_cells`` cells
    are refused before any is built."""
    if not 1 <= len(axes) <= MAX_AXES:
        raise SweepError(["params"], f"one or two axes, not {len(axes)}")
    _check_count(math.prod(len(a.values) for a in axes), max_cells)
    cols = axes[0]
    rows = axes[1] if len(axes) == 2 else None
    by_index = dict(enumerate(axes))
    cells = []
    for r in range(len(rows.values) if rows else 1):
        for c in range(len(cols.values)):
            picks = {0: c, 1: r} if rows else {0: c}
            preset = _validated(_set_values(doc, by_index, picks), by_index, picks)
            values = {a.path: a.values[picks[i]] for i, a in enumerate(axes)}
            labels = [a.labels[picks[i]] for i, a in enumerate(axes)]
            cells.append(Cell(len(cells), r, c, values, labels, preset))
    return cells
