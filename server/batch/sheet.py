"""A contact sheet: the cells of a sweep in a grid, the varied values as column and row
labels, and the JSON index beside it (Pillow's default font)."""

from __future__ import annotations

import io
from typing import Any

from PIL import Image, ImageDraw, ImageFont

from .jobs import Result
from .sweep import Axis, Cell

PAD = 6
BACKGROUND = (24, 26, 32)
TEXT = (230, 230, 230)
FAILED = (110, 20, 20)
ROW_LABELS_MAX = 240  # px: the widest the column of row labels gets
LINE_MAX = 24  # px: a line of the default font, at most (title, column labels)
MAX_SHEET_PIXELS = 64 * 2**20  # the command line's bound (an RGB sheet of 192 MiB)


def sheet_pixels(cols: int, rows: int, size: tuple[int, int]) -> int:
    """At most how many pixels a sheet of cols x rows cells of ``size`` has, labels included."""
    w, h = size
    return (ROW_LABELS_MAX + 2 * PAD + cols * (w + PAD)) * (2 * LINE_MAX + PAD + rows * (h + PAD))


def _font() -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    return ImageFont.load_default()


def _text_size(draw: ImageDraw.ImageDraw, text: str, font: Any) -> tuple[int, int]:
    left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
    return right - left, bottom - top


def compose(axes: list[Axis], cells: list[Cell], results: list[Result], size: tuple[int, int]):
    """The sheet as an RGB image; a failed cell is dark red with its status and kind. Labels
    are cut to fit: column labels to a cell's width, row labels to ROW_LABELS_MAX px."""
    w, h = size
    font = _font()
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    line = _line_height(probe, font)
    cols = axes[0]
    rows = axes[1] if len(axes) == 2 else None
    row_labels = _row_labels(axes, probe, font)
    left, top = _origin(axes, probe, font, row_labels)
    width = left + len(cols.values) * (w + PAD)
    sheet = Image.new("RGB", (width, top + len(row_labels) * (h + PAD)), BACKGROUND)
    draw = ImageDraw.Draw(sheet)
    title = f"columns: {cols.path}" + (f"    rows: {rows.path}" if rows else "")
    draw.text((PAD, PAD // 2), _fit(probe, title, width - PAD, font), fill=TEXT, font=font)
    for c, label in enumerate(cols.labels):
        where = (left + c * (w + PAD), line + PAD // 2)
        draw.text(where, _fit(probe, label, w, font), fill=TEXT, font=font)
    for r, label in enumerate(row_labels):
        draw.text((PAD, top + r * (h + PAD) + h // 2 - line // 2), label, fill=TEXT, font=font)
    by_index = {r.index: r for r in results}
    for cell in cells:
        x, y = left + cell.col * (w + PAD), top + cell.row * (h + PAD)
        result = by_index.get(cell.index)
        if result is not None and result.png is not None:
            with Image.open(io.BytesIO(result.png)) as image:
                sheet.paste(image.convert("RGB"), (x, y))
        else:
            draw.rectangle((x, y, x + w - 1, y + h - 1), fill=FAILED)
            what = f"{result.status} {result.kind}" if result else "not rendered"
            draw.text((x + PAD, y + PAD), _fit(probe, what, w - PAD, font), fill=TEXT, font=font)
    return sheet


def _line_height(probe: ImageDraw.ImageDraw, font: Any) -> int:
    return _text_size(probe, "Ag", font)[1] + 4


def _row_labels(axes: list[Axis], probe: ImageDraw.ImageDraw, font: Any) -> list[str]:
    rows = axes[1] if len(axes) == 2 else None
    return [_fit(probe, t, ROW_LABELS_MAX, font) for t in rows.labels] if rows else [""]


def grid_origin(axes: list[Axis]) -> tuple[int, int]:
    """(left, top): where the first cell starts in the sheet, right of the row labels and below
    the title and the column labels; cell (col, row) starts (col, row) x (size + PAD) on."""
    font = _font()
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    return _origin(axes, probe, font, _row_labels(axes, probe, font))


def _origin(
    axes: list[Axis], probe: ImageDraw.ImageDraw, font: Any, row_labels: list[str]
) -> tuple[int, int]:
    """``grid_origin`` from the row labels as fitted (compose has them already)."""
    left = (
        max(_text_size(probe, t, font)[0] for t in row_labels) + 2 * PAD if len(axes) == 2 else PAD
    )
    return left, 2 * _line_height(probe, font) + PAD  # a title line, then the column labels


def _fit(probe: ImageDraw.ImageDraw, text: str, width: int, font: Any) -> str:
    """The longest start of ``text`` that fits ``width`` px with an ellipsis (all of it if it
    fits): a binary search over the cut, so O(log n) measurements of the text, not n."""
    if _text_size(probe, text, font)[0] <= width:
        return text
    lo, hi = 0, len(text)  # text[:lo] + "…" fits (or lo is 0); text[:hi] + "…" does not
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _text_size(probe, text[:mid] + "…", font)[0] <= width:
            lo = mid
        else:
            hi = mid
    return text[:lo] + "…"


def index(
    name: str,
    axes: list[Axis],
    cells: list[Cell],
    results: list[Result],
    files: dict[int, str],
    size: tuple[int, int],
) -> dict[str, Any]:
    """The JSON index: the axes, and per cell its values, its box in the sheet ([x, y, width,
    height] in pixels, for a viewer to find the cell under a click), file (or URL), status and
    maker."""
    by_index = {r.index: r for r in results}
    left, top = grid_origin(axes)
    w, h = size
    return {
        "preset": name,
        "cell_size": list(size),
        "axes": [
            {"path": a.path, "values": a.values, "labels": a.labels, "entries": a.entries}
            for a in axes
        ],
        "cells": [
            {
                "index": c.index,
                "row": c.row,
                "col": c.col,
                "values": c.values,
                "labels": c.labels,
                "box": [left + c.col * (w + PAD), top + c.row * (h + PAD), w, h],
                "file": files.get(c.index),
                **{
                    k: v
                    for k, v in by_index[c.index].summary().items()
                    if k in ("status", "kind", "message", "node", "renderer", "render_ms")
                },
            }
            for c in cells
            if c.index in by_index
        ],
    }
