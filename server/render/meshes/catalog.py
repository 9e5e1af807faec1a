"""What is known of meshes without building or reading one: the built-ins' names and detail
limits, the file formats a mesh may come in. Plain data, no numpy: the web process validates
presets and lists meshes with it and never builds a mesh (that is the render worker's job,
builtin.py and loader.py, which import numpy and trimesh)."""

from __future__ import annotations

DETAIL_LIMITS = (1, 512)
# Each built-in's largest detail: what renders through the worker in well under the default 5 s
# deadline at the largest size (2048²) with 8x MSAA on llvmpipe, with a 2x margin (measured
# with the cold preparation, the worst normals mode, on a loaded 2-core machine: about 1.3 s
# is the frame itself, whatever the mesh). ~150 k triangles for the surfaces.
# In the order the built-ins are listed (builtin.BUILTIN_MESHES holds their builders).
MAX_DETAIL = {
    "sphere": 192,
    "torus": 192,
    "cube": 112,
    "cylinder": 512,
    "teapot": 48,
    "part": 256,
    "tube": 512,
}
BUILTIN_NAMES = tuple(MAX_DETAIL)

MESH_SUFFIXES = ("obj", "ply", "stl", "glb", "gltf")
# Formats people try that are not read, with what to do instead (the upload's 422 says it).
EXPORT_AS_GLB = "export the model as GLB (Blender: File > Export > glTF 2.0, format glTF Binary)"
OTHER_MESH_FORMATS = {
    "fbx": "an FBX file",
    "blend": "a Blender .blend file",
    "zip": "a ZIP archive",
    "usdz": "a USDZ archive",
    "3ds": "a 3DS file",
    "dae": "a COLLADA file",
}


def other_format_message(what: str) -> str:
    """Why a file of another format is refused (``what``: "this is an FBX file"), naming the
    formats that work."""
    return f"{what}; toonlab reads {', '.join(MESH_SUFFIXES)}: {EXPORT_AS_GLB}"
