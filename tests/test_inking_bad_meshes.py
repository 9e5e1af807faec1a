"""Every edge method renders meshes with bad topology through the real worker: T-junctions,
an edge shared by three faces, zero-area and repeated-vertex faces, and a vertex far off the
others. Never a 500, never a dead worker; the edge counts follow edges.py's documented rules."""

from __future__ import annotations

import numpy as np
import pytest

from server.render.png import decode_png
from tests.helpers import TOKEN

# Two unit squares side by side, the right one split at x = 1.5 only on its top edge
# (a T-junction at (1, 0.5)), two fins on the left square's right edge (three faces on it), a
# zero-area sliver, and a face repeating a vertex.
BAD_OBJ = b"""
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
v 2 1 0
v 1 0.5 0
v 1 0.5 1
v 1 0 1
v 0.5 0.5 0
v 0.5 0.5 0.0000000001
v 1 0.5 -1
f 1 2 3
f 1 3 4
f 2 5 6
f 2 6 7
f 7 6 3
f 2 3 8
f 2 8 9
f 1 10 11
f 4 4 3
f 3 2 12
"""
METHODS = ["surface_angle", "backface", "edge_expansion", "shell", "sobel", "explicit_edges"]


@pytest.fixture(scope="module")
def bad_source(client) -> str:
    octet = {"content-type": "application/octet-stream", **TOKEN}
    r = client.post("/api/meshes?filename=bad.obj", content=BAD_OBJ, headers=octet)
    assert r.status_code == 201, r.text
    return r.json()["source"]


def test_bad_topology_is_classified_not_refused(client, bad_source) -> None:
    r = client.get("/api/meshes/edges", params={"source": bad_source})
    assert r.status_code == 200, r.text
    edges = r.json()["edges"]
    assert edges["nonmanifold"] >= 1  # the fin's foot: three faces on one edge
    assert edges["border"] >= 3  # the outline, and the T-junction's unmatched halves


@pytest.mark.parametrize("technique", METHODS)
def test_every_method_renders_a_bad_mesh(client, bad_source, technique) -> None:
    body = {
        "size": [96, 96],
        "scene": {"mesh": {"source": bad_source, "normals": "flat"}},
        "edges": [{"technique": technique}],
    }
    r = client.post("/api/render", json=body)
    assert r.status_code == 200, r.text[:300]
    pixels = decode_png(r.content)
    assert pixels.shape == (96, 96, 3) and np.isfinite(pixels).all()
    assert client.get("/healthz").status_code == 200


# The Sobel composite runs once per pixel: nested loops of real work there outlast any deadline
# on llvmpipe (its per-loop iteration cap does not stop them).
SLOW_COMPOSITE = """#version 330 core
uniform sampler2D u_image;
out vec4 frag_color;
void main() {
    float acc = 0.0;
    for (int i = 0; i < 20000; ++i)
        for (int j = 0; j < 20000; ++j) acc += sin(float(i * j) + acc);
    frag_color = vec4(texelFetch(u_image, ivec2(gl_FragCoord.xy), 0).rgb + acc * 1e-30, 1.0);
}
"""


def test_an_edge_pass_counts_toward_the_render_deadline(client) -> None:
    """A runaway edge-pass shader (edited in the preset) ends in the same 504 as a runaway
    material, and the worker that is put in its place renders the next request."""
    body = {
        "size": [256, 256],
        "edges": [{"technique": "sobel"}],
        "shaders": {"edges/sobel_composite.frag": SLOW_COMPOSITE},
    }
    r = client.post("/api/render", json=body)
    assert r.status_code == 504, r.text[:200]
    assert r.json()["detail"]["error"] == "timeout"
    again = client.post("/api/render", json={"size": [64, 64], "edges": [{"technique": "shell"}]})
    assert again.status_code == 200
