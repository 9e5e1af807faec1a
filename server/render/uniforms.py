"""Setting uniforms on a moderngl program from plain Python values.

Uniforms a shader does not use are optimised away by the driver; they are skipped silently,
so a user's edited shader may drop any of them. Arrays are padded to their declared length.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from ..schema_types import rgb
from .camera import CameraMatrices, euler_xyz, gl_matrix

if TYPE_CHECKING:  # the preset model imports the technique registry; only its type is used
    from ..preset import Preset

MAX_LIGHTS = 4
MAX_TINTS = 8


def set_uniforms(program: moderngl.Program, values: Mapping[str, Any]) -> None:
    for name, value in values.items():
        member = program.get(name, None)
        if not isinstance(member, moderngl.Uniform):
            continue
        if isinstance(value, list):
            # An array; the driver may report it shorter when only low elements are used.
            rows = list(value)[: member.array_length]
            if member.array_length == 1:
                member.value = rows[0] if rows else member.value
                continue
            filler = rows[-1] if rows else 0.0
            rows += [filler] * (member.array_length - len(rows))
            member.value = rows
        elif isinstance(value, bool):
            member.value = int(value)
        else:
            member.value = value


def scene_uniforms(
    preset: Preset,
    cam: CameraMatrices,
    time: float,
    mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
    frame_index: int = 0,
) -> dict[str, Any]:
    """The uniforms every pass gets (the table in shaders/README.md). ``mouse`` and
    ``frame_index`` are Shadertoy's iMouse and iFrame, as the page sends them."""
    scene = preset.scene
    model = euler_xyz(scene.mesh.rotation)
    normal_matrix = np.linalg.inv(model[:3, :3]).T
    lights = scene.lights[:MAX_LIGHTS]
    dirs = []
    for light in lights:
        d = np.asarray(light.direction, dtype=np.float64)
        dirs.append(tuple((d / np.linalg.norm(d)).tolist()))
    tints = [rgb(c) for c in scene.material_tints] or [(1.0, 1.0, 1.0)]
    # A material id beyond the list reuses the tints cyclically.
    tints = [tints[i % len(tints)] for i in range(MAX_TINTS)]
    return {
        "u_model": gl_matrix(model),
        "u_view": gl_matrix(cam.view),
        "u_proj": gl_matrix(cam.proj),
        "u_normal_matrix": tuple(np.asarray(normal_matrix, np.float32).T.ravel().tolist()),
        "u_eye": tuple(cam.eye.tolist()),
        "u_orthographic": cam.orthographic,
        "u_view_dir": tuple(cam.forward.tolist()),
        "u_light_count": len(lights),
        "u_light_dir": dirs or [(0.0, 0.0, 1.0)],
        "u_light_color": [tuple(c * light.intensity for c in rgb(light.color)) for light in lights]
        or [(0.0, 0.0, 0.0)],
        "u_resolution": (float(preset.width), float(preset.height)),
        "u_time": float(time),
        "u_mouse": tuple(float(m) for m in mouse),
        "u_frame": int(frame_index),
        "u_near": float(cam.near),
        "u_far": float(cam.far),
        "u_material_tint": tints,
    }
