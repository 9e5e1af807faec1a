"""Camera and model matrices (numpy, column-vector convention, as GLSL expects)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.identity(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    t = 1.0 / math.tan(math.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = t / aspect, t
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(height: float, aspect: float, near: float, far: float) -> np.ndarray:
    m = np.identity(4)
    m[0, 0] = 2.0 / (height * aspect)
    m[1, 1] = 2.0 / height
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


def euler_xyz(degrees: tuple[float, float, float]) -> np.ndarray:
    """Rotation about X, then Y, then Z (degrees), as a 4x4."""
    ax, ay, az = (math.radians(d) for d in degrees)
    cx, sx, cy, sy, cz, sz = (
        math.cos(ax),
        math.sin(ax),
        math.cos(ay),
        math.sin(ay),
        math.cos(az),
        math.sin(az),
    )
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    m = np.identity(4)
    m[:3, :3] = rz @ ry @ rx
    return m


@dataclass(frozen=True)
class CameraMatrices:
    view: np.ndarray
    proj: np.ndarray
    eye: np.ndarray
    forward: np.ndarray
    orthographic: bool
    near: float
    far: float


def camera_matrices(camera: object, width: int, height: int) -> CameraMatrices:
    """From a preset camera (PerspectiveCamera or OrthographicCamera) to matrices."""
    eye = np.array(camera.eye, dtype=np.float64)  # type: ignore[attr-defined]
    target = np.array(camera.target, dtype=np.float64)  # type: ignore[attr-defined]
    up = np.array(camera.up, dtype=np.float64)  # type: ignore[attr-defined]
    aspect = width / height
    near, far = camera.near, camera.far  # type: ignore[attr-defined]
    ortho = camera.type == "orthographic"  # type: ignore[attr-defined]
    if ortho:
        proj = orthographic(camera.height, aspect, near, far)  # type: ignore[attr-defined]
    else:
        proj = perspective(camera.fov, aspect, near, far)  # type: ignore[attr-defined]
    forward = (target - eye) / np.linalg.norm(target - eye)
    return CameraMatrices(look_at(eye, target, up), proj, eye, forward, ortho, near, far)


def gl_matrix(m: np.ndarray) -> tuple[float, ...]:
    """A matrix as the column-major float tuple moderngl's uniform.value takes."""
    return tuple(np.asarray(m, dtype=np.float32).T.ravel().tolist())
