"""Reading compressed glTF: a 100 k-triangle model as a plain, a Draco and a meshopt
GLB: parsed and decoded (gltf_reader.read_gltf, against trimesh parsing the plain GLB as the
loader did before), read whole (weld and normalise too: read_mesh_file, what an upload's
inspection costs), and read and prepared for drawing (smooth normals, index rows, edge table).

The model is the teapot at detail 40 (102,080 triangles). The GLBs are written here: Draco by
DracoPy's encoder (14-bit positions, as glTF Transform and Blender default to), meshopt by the
meshopt binding (positions as float rows, triangles by the index codec). Rounds alternate the
forms, and each figure is the median of its rounds (the machine is shared and noisy).
Run: .venv/bin/python bench/gltf_decode.py [--rounds N]
"""

from __future__ import annotations

import argparse
import io
import json
import statistics
import struct
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server.render.meshes import geometry  # noqa: E402
from server.render.meshes.builtin import load_builtin  # noqa: E402
from server.render.meshes.edges import edge_table  # noqa: E402
from server.render.meshes.gltf_reader import read_gltf  # noqa: E402
from server.render.meshes.loader import read_mesh_file  # noqa: E402


def glb(doc: dict, binary: bytes) -> bytes:
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    body += struct.pack("<II", len(binary), 0x004E4942) + binary
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


def document(count: int, triangles: int, lo, hi, views: list, extra: dict) -> dict:
    doc = {
        "asset": {"version": "2.0", "generator": "toonlab bench/gltf_decode.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "accessors": [
            {"componentType": 5126, "type": "VEC3", "count": count, "min": lo, "max": hi},
            {"componentType": 5125, "type": "SCALAR", "count": 3 * triangles},
        ],
        "bufferViews": views,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    }
    doc.update(extra)
    return doc


def files(positions: np.ndarray, faces: np.ndarray) -> dict[str, bytes]:
    import DracoPy
    import meshopt

    pos = np.ascontiguousarray(positions, dtype=np.float32)
    idx = np.ascontiguousarray(faces, dtype=np.uint32).reshape(-1)
    lo, hi = pos.min(axis=0).tolist(), pos.max(axis=0).tolist()
    n, f = len(pos), len(faces)
    # Plain: positions then indices.
    plain = document(
        n,
        f,
        lo,
        hi,
        [
            {"buffer": 0, "byteOffset": 0, "byteLength": pos.nbytes},
            {"buffer": 0, "byteOffset": pos.nbytes, "byteLength": idx.nbytes},
        ],
        {"buffers": [{"byteLength": pos.nbytes + idx.nbytes}]},
    )
    plain["accessors"][0]["bufferView"] = 0
    plain["accessors"][1]["bufferView"] = 1
    out = {"plain": glb(plain, pos.tobytes() + idx.tobytes())}
    # Draco: one stream, the accessors without bufferViews.
    stream = DracoPy.encode(pos, faces, quantization_bits=14, compression_level=7)
    draco = document(n, f, lo, hi, [{"buffer": 0, "byteOffset": 0, "byteLength": len(stream)}], {})
    draco["buffers"] = [{"byteLength": len(stream)}]
    draco["meshes"][0]["primitives"][0]["extensions"] = {
        "KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}
    }
    ext = ["KHR_draco_mesh_compression"]
    draco.update({"extensionsUsed": ext, "extensionsRequired": ext})
    out["draco"] = glb(draco, stream)
    # meshopt: each view compressed into buffer 0; buffer 1 is the fallback (no data).
    vertices = meshopt.encode_gltf_buffer(pos, "ATTRIBUTES")
    triangles = meshopt.encode_gltf_buffer(idx.reshape(-1, 1), "TRIANGLES")
    pad = -len(vertices) % 4
    views = [
        {
            "buffer": 1,
            "byteOffset": 0,
            "byteLength": pos.nbytes,
            "byteStride": 12,
            "extensions": {
                "EXT_meshopt_compression": {
                    "buffer": 0,
                    "byteOffset": 0,
                    "byteLength": len(vertices),
                    "byteStride": 12,
                    "mode": "ATTRIBUTES",
                    "count": n,
                }
            },
        },
        {
            "buffer": 1,
            "byteOffset": pos.nbytes,
            "byteLength": idx.nbytes,
            "extensions": {
                "EXT_meshopt_compression": {
                    "buffer": 0,
                    "byteOffset": len(vertices) + pad,
                    "byteLength": len(triangles),
                    "byteStride": 4,
                    "mode": "TRIANGLES",
                    "count": len(idx),
                }
            },
        },
    ]
    packed = vertices + b"\0" * pad + triangles
    buffers = [
        {"byteLength": len(packed)},
        {
            "byteLength": pos.nbytes + idx.nbytes,
            "extensions": {"EXT_meshopt_compression": {"fallback": True}},
        },
    ]
    ext = ["EXT_meshopt_compression"]
    mo = document(
        n, f, lo, hi, views, {"buffers": buffers, "extensionsUsed": ext, "extensionsRequired": ext}
    )
    mo["accessors"][0]["bufferView"] = 0
    mo["accessors"][1]["bufferView"] = 1
    out["meshopt"] = glb(mo, packed)
    return out


def trimesh_read(data: bytes) -> None:
    """The reference loader: trimesh's glTF reader on the plain GLB."""
    import trimesh

    trimesh.load(io.BytesIO(data), file_type="glb", force="scene", process=False).dump()


def timed(fn: Callable[[], object]) -> float:
    start = time.perf_counter()
    fn()
    return (time.perf_counter() - start) * 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    import DracoPy  # noqa: F401  (imported once before timing, as the worker keeps it)
    import meshopt  # noqa: F401
    import trimesh  # noqa: F401

    model = load_builtin("teapot", 40)
    glbs = files(model.positions, model.faces)
    for name, data in glbs.items():
        read = read_mesh_file(data, "glb", name, 2_000_000).mesh
        print(f"{name:8s} {len(data) / 1024:8.1f} KiB  {read.triangle_count} triangles")
    times: dict[str, list[float]] = {}
    for _ in range(args.rounds):
        times.setdefault("parse plain, trimesh (before)", []).append(
            timed(lambda: trimesh_read(glbs["plain"]))
        )
        for name, data in glbs.items():
            times.setdefault(f"parse + decode {name}", []).append(
                timed(lambda d=data: read_gltf(d, "glb", 2_000_000))
            )
            times.setdefault(f"read {name}", []).append(
                timed(lambda d=data: read_mesh_file(d, "glb", "m", 2_000_000))
            )

            def prepared(d: bytes = data) -> None:
                mesh = read_mesh_file(d, "glb", "m", 2_000_000).mesh
                geometry.index_rows(geometry.vertex_rows(mesh, "smooth"))
                edge_table(mesh, 60.0)

            times.setdefault(f"read + prepare {name}", []).append(timed(prepared))
    print(f"median of {args.rounds} alternating rounds, ms:")
    for name, values in times.items():
        print(f"  {name:28s} {statistics.median(values):8.1f}  (min {min(values):.1f})")


if __name__ == "__main__":
    main()
