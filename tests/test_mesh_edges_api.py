"""GET /api/meshes/edges: the edge classes of a mesh, counted in the worker, field by field."""

from __future__ import annotations


def test_cube_counts(client) -> None:
    r = client.get("/api/meshes/edges", params={"source": "builtin:cube", "detail": 1})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["source"] == "builtin:cube" and body["crease_angle"] == 60.0
    assert body["triangles"] == 12 and body["vertices"] == 8
    edges = body["edges"]
    assert edges["edges"] == 18 and edges["crease"] == 12 and edges["border"] == 0


def test_tube_borders_and_sphere_creases(client) -> None:
    tube = client.get("/api/meshes/edges", params={"source": "builtin:tube", "detail": 16}).json()
    assert tube["edges"]["border"] == 32
    sphere = client.get("/api/meshes/edges", params={"source": "builtin:sphere"}).json()
    assert sphere["edges"]["crease"] == 0


def test_crease_angle_is_between_face_normals(client) -> None:
    """The cube's faces meet at 90° between normals: creases under 90°, none over it."""
    under = client.get(
        "/api/meshes/edges", params={"source": "builtin:cube", "crease_angle": 89}
    ).json()
    over = client.get(
        "/api/meshes/edges", params={"source": "builtin:cube", "crease_angle": 91}
    ).json()
    assert under["edges"]["crease"] == 12 and over["edges"]["crease"] == 0


def test_bad_queries_are_422s_naming_the_parameter(client) -> None:
    r = client.get("/api/meshes/edges", params={"source": "nope"})
    assert r.status_code == 422
    assert r.json()["detail"]["errors"][0]["loc"] == ["query", "source"]
    r = client.get("/api/meshes/edges", params={"source": "builtin:sphere", "detail": 9999})
    assert r.status_code == 422
    r = client.get("/api/meshes/edges", params={"source": "builtin:sphere", "detail": 300})
    assert r.status_code == 422
    assert r.json()["detail"]["errors"][0]["loc"] == ["query", "detail"]
    r = client.get("/api/meshes/edges", params={"source": "file:missing.obj"})
    assert r.status_code == 422 and r.json()["detail"]["error"] == "mesh"
