"""Small helpers shared by the tests."""

from __future__ import annotations

from typing import Any

from server.preset import Preset

TOKEN = {"X-Toonlab-Token": "test-token"}


def preset(**changes: Any) -> Preset:
    """A default preset with nested changes, e.g. preset(material={...}, size=[64, 64])."""
    return Preset.model_validate({"size": [64, 64], **changes})


def ortho_sphere(
    params: dict[str, Any],
    size: int = 128,
    light=(0.3, 0.5, 0.81),
    technique: str = "cel",
    **scene: Any,
) -> Preset:
    """A unit sphere seen by an orthographic camera down -Z: at pixel (x, y) the normal is
    known analytically, which the equation tests use."""
    return Preset.model_validate(
        {
            "name": "ortho-sphere",
            "size": [size, size],
            "scene": {
                "mesh": {"source": "builtin:sphere", "detail": 128},
                "camera": {
                    "type": "orthographic",
                    "eye": [0, 0, 5],
                    "target": [0, 0, 0],
                    "up": [0, 1, 0],
                    "height": 2.2,
                },
                "lights": [{"direction": list(light)}],
                "background": "#000000",
                **scene,
            },
            "material": {"technique": technique, "params": params},
        }
    )
