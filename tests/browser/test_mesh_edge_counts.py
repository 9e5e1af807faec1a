"""The mesh picker shows the edge classes of the current mesh (GET /api/meshes/edges)."""

from __future__ import annotations

import httpx

from .pageutil import doc_get, open_app

COUNTS = "document.querySelector('.edge-counts').textContent"


def expected(server, source: str, detail: int | None) -> str:  # noqa: ANN001
    params = {"source": source} | ({"detail": detail} if detail is not None else {})
    e = httpx.get(f"{server.url}/api/meshes/edges", params=params).json()["edges"]
    return f"edges {e['edges']} · crease {e['crease']} · border {e['border']}"


def test_edge_counts_follow_the_mesh(page, server) -> None:
    open_app(page, server)
    page.wait_for_function(f"{COUNTS}.startsWith('edges ')")
    for source in ("builtin:cube", "builtin:tube"):
        page.select_option("select[aria-label=mesh]", source)
        want = expected(server, source, doc_get(page, "scene.mesh.detail"))
        page.wait_for_function(f"(want) => {COUNTS}.startsWith(want)", arg=want)
    # The tube is open: its two rims are border edges, which the page shows.
    assert "border 0" not in page.evaluate(COUNTS)
