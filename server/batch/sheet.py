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


def _font() -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    return ImageFont.load_default()


def _text_size(draw: ImageDraw.ImageDraw, text: str, font: Any) -> tuple[int, int]:
    left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
    return right - left, bottom - top


def compose(axes: list[Axis], cells: list[Cell], results: list[Result], size: tuple[int, int]):
    """The sheet as an RGB image; a failed cell is dark red with its status and kind."""
    w, h = size
    font = _font()
    line = _line_height(font)
    cols = axes[0]
    rows = axes[1] if len(axes) == 2 else None
    row_labels = rows.labels if rows else [""]
    left, top = grid_origin(axes)
    sheet = Image.new(
        "RGB",
        (left + len(cols.values) * (w + PAD), top + len(row_labels) * (h + PAD)),
        BACKGROUND,
    )
    draw = ImageDraw.Draw(sheet)
    title = f"columns: {cols.path}" + (f"    rows: {rows.path}" if rows else "")
    draw.text((PAD, PAD // 2), title, fill=TEXT, font=font)
    for c, label in enumerate(cols.labels):
        draw.text(
            (left + c * (w + PAD), line + PAD // 2), _fit(label, w, font), fill=TEXT, font=font
        )
    for r, label in enumerate(row_labels):
        draw.text((PAD, top + r * (h + PAD) + h // 2 - line // 2), label, fill=TEXT, font=font)
    by_index = {r.index: r for r in results}
    for cell in cells:
        x, y = left + cell.col * (w + PAD), top + cell.row * (h + PAD)
        result = by_index.get(cell.index)
        if result is not None and result.png is not None:
            sheet.paste(Image.open(io.BytesIO(result.png)).convert("RGB"), (x, y))
        else:
            draw.rectangle((x, y, x + w - 1, y + h - 1), fill=FAILED)
            what = f"{result.status} {result.kind}" if result else "not rendered"
            draw.text((x + PAD, y + PAD), _fit(what, w - PAD, font), fill=TEXT, font=font)
    return sheet


def _line_height(font: Any) -> int:
    return _text_size(ImageDraw.Draw(Image.new("RGB", (1, 1))), "Ag", font)[1] + 4


def grid_origin(axes: list[Axis]) -> tuple[int, int]:
    """(left, top): where the first cell starts in the sheet, right of the row labels and below
    the title and the column labels; cell (col, row) starts (col, row) x (size + PAD) on."""
    font = _font()
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    rows = axes[1] if len(axes) == 2 else None
    left = max(_text_size(probe, t, font)[0] for t in rows.labels) + 2 * PAD if rows else PAD
    return left, 2 * _line_height(font) + PAD  # a title line, then the column labels


def _fit(text: str, width: int, font: Any) -> str:
    """The label cut with an ellipsis to fit the cell's width."""
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    if _text_size(probe, text, font)[0] <= width:
        return text
    while text and _text_size(probe, text + "…", font)[0] > width:
        text = text[:-1]
    return text + "…"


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
