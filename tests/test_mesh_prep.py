"""Fast mesh preparation gives what the pairwise version gave.

tests/mesh_reference.py holds the previous weld, corner normals and row indexing; the goldens
were rendered with their results, so the near-linear versions must reproduce them: normals
within 1e-5, welding and indexing exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from server.render.meshes.builtin import load_builtin
from server.render.meshes.geometry import (
    MAX_CREASE_PAIRS,
    corner_normals,
    index_rows,
    prepare,
    vertex_rows,
    weld,
)
from server.render.meshes.mesh import MeshError, make_mesh
from tests.mesh_reference import reference_corner_normals, reference_index_rows, reference_weld

BUILTINS = [
    (name, detail)
    for name in ("sphere", "torus", "cube", "cylinder", "teapot", "part")
    for detail in (None, 1, 3, 16)
]
ANGLES = (0.0, 1.0, 30.0, 60.0, 89.9, 90.0, 120.0, 179.0, 180.0)


def random_meshes():
    rng = np.random.default_rng(0)
    out = []
    for seed in range(4):
        pos = rng.normal(size=(200, 3))
        faces = rng.integers(0, 200, (1500, 3))
        out.append(weld(make_mesh(pos, faces, rng.integers(0, 1 + seed, 1500))))
    # A folded strip: coplanar runs, exact 90° folds and a zero-sum vertex (opposite faces).
    grid = np.array([[x, 0.0, z] for x in range(4) for z in range(3)], float)
    grid[6:, 1] = grid[6:, 0] - 1.0
    faces = [[i * 3 + j, i * 3 + j + 1, i * 3 + j + 3] for i in range(3) for j in range(2)]
    out.append(make_mesh(grid, np.array(faces)))
    out.append(make_mesh(np.eye(3), np.array([[0, 1, 2], [0, 2, 1]])))  # back to back
    return out


MESHES = [load_builtin(n, d) for n, d in BUILTINS] + random_meshes()
IDS = [f"{n}-{d}" for n, d in BUILTINS] + [
    f"random-{i}" for i in range(len(MESHES) - len(BUILTINS))
]


@pytest.mark.parametrize("mesh", MESHES, ids=IDS)
def test_normals_match_the_pairwise_reference(mesh):
    for angle in ANGLES:
        got, want = corner_normals(mesh, angle), reference_corner_normals(mesh, angle)
        assert got.shape == want.shape
        assert np.abs(got - want).max() < 1e-5, angle


@pytest.mark.parametrize("mesh", MESHES, ids=IDS)
def test_prepared_buffers_equal_the_reference_rows_deduplicated(mesh):
    for normals in ("smooth", "flat", "auto"):
        for crease in (1.0, 30.0, 60.0):
            rows = vertex_rows(mesh, normals, crease)
            want_v, want_i = reference_index_rows(rows)
            got_v, got_i = index_rows(rows)
            assert np.array_equal(got_v, want_v) and np.array_equal(got_i, want_i)
            got_v, got_i = prepare(mesh, normals, crease)
            assert np.array_equal(got_v, want_v) and np.array_equal(got_i, want_i)


@pytest.mark.parametrize("mesh", MESHES, ids=IDS)
def test_weld_equals_the_reference(mesh):
    soup = make_mesh(mesh.positions[mesh.faces].reshape(-1, 3), np.arange(3 * len(mesh.faces)))
    for quantum in (None, 1e-5, 1e-9):
        got, want = weld(soup, quantum), reference_weld(soup, quantum)
        assert np.array_equal(got.positions, want.positions)
        assert np.array_equal(got.faces, want.faces)
        assert np.array_equal(got.face_material, want.face_material)


def test_index_rows_survives_a_hash_collision(monkeypatch):
    """Every row is checked against its group's first, so equal hashes never merge rows."""
    from server.render.meshes import geometry

    monkeypatch.setattr(geometry, "_row_hash", lambda words: np.zeros(len(words), np.uint64))
    rows = vertex_rows(load_builtin("part", 2), "auto")
    got_v, got_i = index_rows(rows)
    want_v, want_i = reference_index_rows(rows)
    assert np.array_equal(got_v, want_v) and np.array_equal(got_i, want_i)


def test_a_huge_fan_is_refused_for_auto_normals_only():
    """One vertex shared by every triangle of a crumpled fan: pairwise work is degree², so
    'auto' refuses it with a mesh error (a 422) while smooth and flat are linear."""
    n = int(MAX_CREASE_PAIRS**0.5) + 10
    rng = np.random.default_rng(1)
    rim = np.c_[np.cos(np.arange(n)), rng.normal(size=n), np.sin(np.arange(n))]
    pos = np.vstack([[0.0, 0.0, 0.0], rim])
    faces = np.c_[np.zeros(n, int), 1 + np.arange(n), 1 + (np.arange(n) + 1) % n]
    fan = make_mesh(pos, faces)
    with pytest.raises(MeshError, match="too many for crease-split normals"):
        prepare(fan, "auto", 30.0)
    assert len(prepare(fan, "smooth")[1]) == 3 * n
