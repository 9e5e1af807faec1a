"""A Drawing as SVG 1.1: the viewBox is the preset's size in pixels (so the file overlays the
PNG render), each group a ``<g>`` with an id and class (``silhouette``, ``crease``, ...; hidden
pieces as ``hidden-crease`` with classes ``hidden crease``) that carries its stroke, each
polyline one ``<path>``; the shaded image, when asked for, an embedded PNG underneath."""

from __future__ import annotations

import base64
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from ..png import encode_png
from .drawing import HIDDEN_DASH, Drawing, Group

SVG_NS = "http://www.w3.org/2000/svg"


def hex_color(rgb: tuple[float, float, float]) -> str:
    return "#" + "".join(f"{round(min(max(c, 0.0), 1.0) * 255):02x}" for c in rgb)


def number(value: float) -> str:
    """A coordinate to 1/100 px, without trailing zeros ("12", "3.5", "-0.25")."""
    text = f"{value:.2f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def path_data(points: np.ndarray, closed: bool) -> str:
    coords = [f"{number(x)} {number(y)}" for x, y in points.tolist()]
    return "M" + coords[0] + "".join("L" + c for c in coords[1:]) + ("Z" if closed else "")


def group_attributes(group: Group) -> str:
    style = group.style
    classes = f"hidden {group.name}" if group.hidden else group.name
    width = min(style.width, 1.0) if group.hidden else style.width
    attrs = {
        "id": group.element_id,
        "class": classes,
        "fill": "none",
        "stroke": hex_color(style.color),
        "stroke-width": number(width),
        "stroke-linecap": "butt" if group.hidden else "round",
        "stroke-linejoin": "round",
    }
    if group.hidden:
        attrs["stroke-dasharray"] = " ".join(number(v) for v in HIDDEN_DASH)
    return " ".join(f"{k}={quoteattr(v)}" for k, v in attrs.items())


def write_svg(drawing: Drawing) -> bytes:
    w, h = drawing.width, drawing.height
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="{SVG_NS}" xmlns:xlink="http://www.w3.org/1999/xlink" version="1.1" '
        f'width="{w}" height="{h}" viewBox="0 0 {w} {h}">',
        f"<title>{escape(drawing.title)}</title>",
        "<desc>toonlab vector export: the visible edges of the preset's explicit-edges drawing"
        " (silhouettes, borders, creases, material edges), hidden lines removed</desc>",
    ]
    if drawing.underlay is not None:
        data = base64.b64encode(encode_png(drawing.underlay)).decode("ascii")
        out.append(
            f'<image id="shaded" x="0" y="0" width="{w}" height="{h}" '
            f'preserveAspectRatio="none" xlink:href="data:image/png;base64,{data}"/>'
        )
    for group in drawing.groups:
        out.append(f"<g {group_attributes(group)}>")
        out.extend(
            f'<path d="{path_data(p, c)}"/>' for p, c in zip(group.paths, group.closed, strict=True)
        )
        out.append("</g>")
    out.append("</svg>")
    return ("\n".join(out) + "\n").encode("utf-8")
