"""The vector export through the REST API (POST /api/render?format=svg|pdf) and the command line
(toonlab render -o FILE.svg|.pdf): what comes back, its headers, and every refusal in the
project's error shape."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path

import pypdf
import pytest
from fastapi.testclient import TestClient
from pypdf.generic import ContentStream

from server.config import REPO_ROOT

from .conftest import PRESETS, make_settings

SVG = "{http://www.w3.org/2000/svg}"
PART = json.loads((PRESETS / "gooch-illustration-part.json").read_text())


def svg_paths(data: bytes) -> dict[str, int]:
    root = ET.fromstring(data)
    return {g.get("id"): len(g.findall(f"{SVG}path")) for g in root.iter(f"{SVG}g")}


def pdf_strokes(data: bytes) -> int:
    reader = pypdf.PdfReader(io.BytesIO(data))
    ops = ContentStream(reader.pages[0].get_contents(), reader).operations
    return sum(op == b"S" for _, op in ops)


def test_svg_answer_and_its_path_counts(client) -> None:
    r = client.post("/api/render?format=svg", json=PART)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "image/svg+xml"
    counts = json.loads(r.headers["x-paths"])
    assert counts == svg_paths(r.content)
    assert list(counts) == ["material", "border", "crease", "silhouette"]
    assert counts["silhouette"] >= 1 and counts["crease"] >= 1
    assert float(r.headers["x-export-ms"]) > 0


def test_pdf_answer_has_the_same_paths(client) -> None:
    svg = client.post("/api/render?format=svg&hidden=true", json=PART)
    pdf = client.post("/api/render?format=pdf&hidden=true", json=PART)
    assert pdf.status_code == 200, pdf.text
    assert pdf.headers["content-type"] == "application/pdf"
    assert pdf.content.startswith(b"%PDF-1.7")
    counts = json.loads(pdf.headers["x-paths"])
    assert counts == json.loads(svg.headers["x-paths"])
    assert any(k.startswith("hidden-") and n > 0 for k, n in counts.items())
    assert pdf_strokes(pdf.content) == sum(counts.values())


def test_underlay_embeds_the_shaded_image(client) -> None:
    r = client.post("/api/render?format=svg&underlay=true", json=PART)
    assert r.status_code == 200, r.text
    root = ET.fromstring(r.content)
    assert len(root.findall(f"{SVG}image")) == 1
    plain = client.post("/api/render?format=svg", json=PART)
    assert ET.fromstring(plain.content).findall(f"{SVG}image") == []


def test_a_target_with_a_vector_format_is_refused(client) -> None:
    r = client.post("/api/render?format=svg&target=normal", json=PART)
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert detail["error"] == "validation"
    assert detail["errors"][0]["loc"] == ["query", "target"]
    assert "format=svg" in detail["message"]


def test_an_unknown_format_is_refused(client) -> None:
    r = client.post("/api/render?format=eps", json=PART)
    assert r.status_code == 422
    assert r.json()["detail"]["errors"][0]["loc"] == ["query", "format"]


@pytest.fixture(scope="module")
def small_limit_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    from server.api.app import create_app

    settings = make_settings(tmp_path_factory.mktemp("vector-limit"), max_vector_edges=1000)
    with TestClient(create_app(settings), base_url="http://127.0.0.1:8000") as c:
        yield c


def test_a_mesh_over_the_edge_limit_is_a_422_naming_it(small_limit_client) -> None:
    teapot = json.loads((PRESETS / "gooch-illustration-teapot.json").read_text())
    for fmt in ("svg", "pdf"):
        r = small_limit_client.post(f"/api/render?format={fmt}", json=teapot)
        assert r.status_code == 422, r.text
        detail = r.json()["detail"]
        assert detail["error"] == "limit"
        assert "at most 1000 (TOONLAB_MAX_VECTOR_EDGES)" in detail["message"]
    # The part (1428 edges) too; a small mesh still exports, and PNG renders are unaffected.
    cube = json.loads(json.dumps(PART))
    cube["scene"]["mesh"] = {"source": "builtin:cube", "normals": "flat"}
    assert small_limit_client.post("/api/render?format=svg", json=cube).status_code == 200
    assert small_limit_client.post("/api/render", json=teapot).status_code == 200


# -- the command line --------------------------------------------------------------------------


def toonlab(*args: str, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "server.cli", *args],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, **env},
    )


def test_render_command_writes_svg_and_pdf_by_suffix(tmp_path: Path) -> None:
    src = str(PRESETS / "gooch-illustration-part.json")
    svg, pdf = tmp_path / "part.svg", tmp_path / "part.pdf"
    done = toonlab("render", src, "-o", str(svg), "--hidden")
    assert done.returncode == 0, done.stderr
    counts = svg_paths(svg.read_bytes())
    assert counts["hidden-crease"] > 0
    assert f"{counts['silhouette']} silhouette" in done.stdout
    done = toonlab("render", src, "-o", str(pdf), "--hidden")
    assert done.returncode == 0, done.stderr
    assert pdf_strokes(pdf.read_bytes()) == sum(counts.values())


def test_render_command_refuses_vector_options_it_cannot_honour(tmp_path: Path) -> None:
    src = str(PRESETS / "gooch-illustration-part.json")
    png = toonlab("render", src, "-o", str(tmp_path / "x.png"), "--hidden")
    assert png.returncode == 2 and ".svg or .pdf" in png.stderr
    target = toonlab("render", src, "-o", str(tmp_path / "x.svg"), "--target", "normal")
    assert target.returncode == 2 and "--target" in target.stderr
    limited = toonlab("render", src, "-o", str(tmp_path / "x.svg"), TOONLAB_MAX_VECTOR_EDGES="100")
    assert limited.returncode == 1 and "TOONLAB_MAX_VECTOR_EDGES" in limited.stderr
    assert not (tmp_path / "x.svg").exists()
