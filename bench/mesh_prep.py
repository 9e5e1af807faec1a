"""Mesh preparation speed: weld + normals + index rows at ~1 M triangles.

Meshes: the sphere at detail 512 (1,046,528 triangles) and the cube at detail 289 (1,002,252),
each welded from a triangle soup (three vertices a triangle, as an STL file arrives), and a
random 1 M-triangle mesh over 170 k vertices, where every vertex is a crease at any angle: the
worst case for 'auto'. Prints the best of --runs for each stage and mode; --reference also
times the previous implementation (tests/mesh_reference.py). The target is under 1 s for
weld + normals + index rows with 'smooth' and 'flat'.
Run: .venv/bin/python bench/mesh_prep.py [--runs N] [--reference]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server.render.meshes import geometry  # noqa: E402
from server.render.meshes.builtin import cube, sphere  # noqa: E402
from server.render.meshes.mesh import MeshData, make_mesh  # noqa: E402

MODES = {"smooth": 180.0, "flat": 0.0, "auto": 30.0}


def soup(mesh: MeshData) -> MeshData:
    """The same triangles with three vertices each: what welding starts from for an STL."""
    return make_mesh(mesh.positions[mesh.faces].reshape(-1, 3), np.arange(3 * len(mesh.faces)))


def random_mesh(triangles: int, vertices: int) -> MeshData:
    rng = np.random.default_rng(7)
    return make_mesh(rng.normal(size=(vertices, 3)), rng.integers(0, vertices, (triangles, 3)))


def best(fn: Callable[[], object], runs: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(runs):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


def rows(mesh: MeshData, angle: float, corner_normals: Callable) -> np.ndarray:
    out = np.empty((len(mesh.faces), 3, 7), dtype=np.float32)
    out[:, :, 0:3] = mesh.positions[mesh.faces]
    out[:, :, 3:6] = corner_normals(mesh, angle)
    out[:, :, 6] = mesh.face_material[:, None]
    return out.reshape(-1, 7)


def measure(label: str, raw: MeshData, runs: int, impl: dict[str, Callable]) -> None:
    t_weld, mesh = best(lambda: impl["weld"](raw), runs)
    assert isinstance(mesh, MeshData)
    print(f"{label}: {mesh.triangle_count:,} triangles, {mesh.vertex_count:,} vertices")
    print(f"  weld ({raw.vertex_count:,} input vertices)  {t_weld * 1000:8.0f} ms")
    for mode, angle in MODES.items():
        if "prepare" in impl:  # normals and index rows in one, as the GPU cache calls it
            t_prep, _ = best(lambda m=mode: impl["prepare"](mesh, m, MODES["auto"]), runs)
            total = t_weld + t_prep
            print(
                f"  {mode:6s} normals + index {t_prep * 1000:6.0f} ms,"
                f" with weld {total * 1000:6.0f} ms"
            )
            continue
        t_norm, r = best(lambda a=angle: rows(mesh, a, impl["corner_normals"]), runs)
        t_index, _ = best(lambda r=r: impl["index_rows"](r), runs)
        total = t_weld + t_norm + t_index
        print(
            f"  {mode:6s} normals {t_norm * 1000:6.0f} ms, index rows {t_index * 1000:6.0f} ms,"
            f" weld + normals + index {total * 1000:6.0f} ms"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--reference", action="store_true", help="also time the old code")
    args = parser.parse_args()
    impls = {"current": {n: getattr(geometry, n) for n in ("weld", "prepare")}}
    if args.reference:
        from tests import mesh_reference as ref

        impls["reference"] = {
            "weld": ref.reference_weld,
            "corner_normals": ref.reference_corner_normals,
            "index_rows": ref.reference_index_rows,
        }
    meshes = {
        "sphere 512": soup(sphere(512)),
        "cube 289": soup(cube(289)),
        "random": random_mesh(1_000_000, 170_000),
    }
    for name, impl in impls.items():
        print(f"== {name}")
        for label, raw in meshes.items():
            measure(label, raw, args.runs, impl)


if __name__ == "__main__":
    main()
