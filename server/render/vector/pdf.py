"""A Drawing as a one-page PDF 1.7, written here (a few objects; no library needed).

The page is the preset's size with 1 px = 1 pt; the content stream first draws the shaded
image when there is one (an RGB image XObject, Flate-compressed), then flips y (``1 0 0 -1 0 H
cm``) so every coordinate is the SVG's, and strokes each group inside its own optional content
group (a PDF layer named like the SVG group's id), one path painting operator (``S``) per
polyline, so the SVG and the PDF have the same paths.
"""

from __future__ import annotations

import zlib

from .drawing import HIDDEN_DASH, Drawing, Group
from .svg import number


def _pdf_text(text: str) -> str:
    """A PDF literal string of printable ASCII (anything else becomes '?')."""
    safe = "".join(c if 32 <= ord(c) < 127 else "?" for c in text)
    return "(" + safe.replace("\\", "\\\\").replace("(", "\\(").replace(")", "\\)") + ")"


def _group_ops(group: Group, tag: str) -> list[str]:
    style = group.style
    r, g, b = (min(max(c, 0.0), 1.0) for c in style.color)
    width = min(style.width, 1.0) if group.hidden else style.width
    ops = [f"/OC /{tag} BDC", "q", f"{number(r)} {number(g)} {number(b)} RG", f"{number(width)} w"]
    if group.hidden:
        ops += ["0 J 1 j", f"[{' '.join(number(v) for v in HIDDEN_DASH)}] 0 d"]
    else:
        ops += ["1 J 1 j"]
    for points, closed in zip(group.paths, group.closed, strict=True):
        coords = points.tolist()
        parts = [f"{number(coords[0][0])} {number(coords[0][1])} m"]
        parts += [f"{number(x)} {number(y)} l" for x, y in coords[1:]]
        parts.append("h S" if closed else "S")
        ops.append(" ".join(parts))
    ops += ["Q", "EMC"]
    return ops


def write_pdf(drawing: Drawing) -> bytes:
    w, h = drawing.width, drawing.height
    objects: list[bytes] = []  # object n is objects[n - 1]

    def add(body: bytes) -> int:
        objects.append(body)
        return len(objects)

    def stream(header: str, data: bytes) -> bytes:
        return f"<< {header} /Length {len(data)} >>\nstream\n".encode() + data + b"\nendstream"

    catalog = add(b"")  # filled in below, once the layers are known
    pages = add(b"")
    ops: list[str] = []
    resources: list[str] = []
    if drawing.underlay is not None:
        pixels = drawing.underlay
        image = add(
            stream(
                f"/Type /XObject /Subtype /Image /Width {pixels.shape[1]} /Height "
                f"{pixels.shape[0]} /ColorSpace /DeviceRGB /BitsPerComponent 8 "
                "/Filter /FlateDecode",
                zlib.compress(pixels.tobytes(), 6),
            )
        )
        resources.append(f"/XObject << /Im1 {image} 0 R >>")
        ops += ["q", f"{w} 0 0 {h} 0 0 cm", "/Im1 Do", "Q"]
    ops.append(f"1 0 0 -1 0 {h} cm")
    layers: list[int] = []
    tags: list[str] = []
    for i, group in enumerate(drawing.groups):
        layers.append(add(f"<< /Type /OCG /Name {_pdf_text(group.element_id)} >>".encode()))
        tags.append(f"oc{i}")
        ops += _group_ops(group, tags[-1])
    if layers:
        props = " ".join(f"/{t} {n} 0 R" for t, n in zip(tags, layers, strict=True))
        resources.append(f"/Properties << {props} >>")
    content = add(stream("/Filter /FlateDecode", zlib.compress("\n".join(ops).encode(), 6)))
    page = add(
        f"<< /Type /Page /Parent {pages} 0 R /MediaBox [0 0 {w} {h}] /Contents {content} 0 R "
        f"/Resources << {' '.join(resources)} >> >>".encode()
    )
    info = add(
        f"<< /Title {_pdf_text(drawing.title)} /Producer (toonlab vector export) >>".encode()
    )
    refs = " ".join(f"{n} 0 R" for n in layers)
    oc = f" /OCProperties << /OCGs [{refs}] /D << /Order [{refs}] >> >>" if layers else ""
    objects[catalog - 1] = f"<< /Type /Catalog /Pages {pages} 0 R{oc} >>".encode()
    objects[pages - 1] = f"<< /Type /Pages /Kids [{page} 0 R] /Count 1 >>".encode()

    out = bytearray(b"%PDF-1.7\n%\xe2\xe3\xcf\xd3\n")
    offsets = []
    for n, body in enumerate(objects, start=1):
        offsets.append(len(out))
        out += f"{n} 0 obj\n".encode() + body + b"\nendobj\n"
    xref = len(out)
    out += f"xref\n0 {len(objects) + 1}\n0000000000 65535 f \n".encode()
    out += b"".join(f"{o:010d} 00000 n \n".encode() for o in offsets)
    out += (
        f"trailer\n<< /Size {len(objects) + 1} /Root {catalog} 0 R /Info {info} 0 R >>\n"
        f"startxref\n{xref}\n%%EOF\n"
    ).encode()
    return bytes(out)
