"""The SVG and PDF export buttons: each downloads the open preset's visible edges as the server
draws them, and a refusal shows its message."""

from __future__ import annotations

import io
import json
import urllib.request
import xml.etree.ElementTree as ET
from pathlib import Path

import pypdf
from pypdf.generic import ContentStream

from .pageutil import open_app

SVG = "{http://www.w3.org/2000/svg}"


def post_render(server, preset: dict, query: str) -> bytes:  # noqa: ANN001
    request = urllib.request.Request(
        f"{server.url}/api/render?{query}",
        data=json.dumps(preset).encode(),
        headers={"Content-Type": "application/json"},
        method="POST",
    )
    with urllib.request.urlopen(request, timeout=60) as reply:
        return reply.read()


def test_svg_and_pdf_buttons_download_the_drawing(page, server) -> None:
    open_app(page, server, "gooch-illustration-part")
    preset = page.evaluate("() => window.toonlab.doc.preset")
    with page.expect_download() as info:
        page.locator("#btn-export-svg").click()
    svg = info.value
    assert svg.suggested_filename == "gooch-illustration-part.svg"
    data = Path(svg.path()).read_bytes()
    assert data == post_render(server, preset, "format=svg&time=0")
    root = ET.fromstring(data)
    ids = [g.get("id") for g in root.iter(f"{SVG}g")]
    assert ids == ["material", "border", "crease", "silhouette"]
    paths = len(root.findall(f".//{SVG}path"))
    assert paths > 0

    with page.expect_download() as info:
        page.locator("#btn-export-pdf").click()
    pdf = info.value
    assert pdf.suggested_filename == "gooch-illustration-part.pdf"
    reader = pypdf.PdfReader(io.BytesIO(Path(pdf.path()).read_bytes()))
    ops = ContentStream(reader.pages[0].get_contents(), reader).operations
    assert sum(op == b"S" for _, op in ops) == paths


def test_a_refused_export_shows_the_servers_message(page, server) -> None:
    open_app(page, server)
    body = {
        "detail": {
            "error": "limit",
            "message": "the mesh has 9 edges; a vector export takes at most 1 "
            "(TOONLAB_MAX_VECTOR_EDGES)",
        }
    }
    page.route(
        "**/api/render?format=svg*",
        lambda route: route.fulfill(
            status=422, content_type="application/json", body=json.dumps(body)
        ),
    )
    page.locator("#btn-export-svg").click()
    page.wait_for_function(
        "() => [...document.querySelectorAll('.toast')]"
        ".some((t) => t.textContent.includes('TOONLAB_MAX_VECTOR_EDGES'))"
    )
    toast = page.locator(".toast", has_text="TOONLAB_MAX_VECTOR_EDGES").first.text_content()
    assert toast.startswith("Could not export SVG")
