"""A per-pixel effect is its parameter model and one GLSL function file: declared from a
temporary module (its library written into a copy of the shaders folder, nothing else added),
it renders alone, fused after another effect (the same pixels as unfused, one pass that
includes only its run's libraries), and as a stencil area's effect (only inside the area),
each against the frame computed here from the plain render."""

from __future__ import annotations

import shutil

import numpy as np

from server.config import REPO_ROOT

from .helpers import run_script

TINT_GLSL = """#version 330 core
// A test effect: each channel scaled by a factor.
vec4 tint_effect(vec4 c, vec3 factor) {
    return vec4(c.rgb * factor, 1.0);
}
"""

SCRIPT = """
import json, sys
from pathlib import Path
import numpy as np
from pydantic import BaseModel, ConfigDict

from server.techniques import register
from server.techniques.post.common import Addressing, addressing_field, per_pixel_effect


class TintParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    factor: tuple[float, float, float] = (1.0, 0.5, 0.25)
    addressing: Addressing = addressing_field()


register(
    per_pixel_effect(
        "tint",
        title="Tint",
        description="Each channel scaled by a factor.",
        params=TintParams,
        function="tint_effect",
        arguments=(("u_factor", "vec3"),),
        uniforms=lambda p, scene: {"u_factor": p.factor},
    )
)

# Imported after the declaration, as the registry's list imports every technique first.
from server.pipeline import build_graph
from server.preset import Preset
from server.render.gl_context import create_context
from server.render.renderer import Renderer
from server.targets import available_targets

tmp = Path(sys.argv[1])
renderer = Renderer(
    create_context(), tmp / "shaders", tmp / "meshes", tmp / "uploads", planner=build_graph
)
base = {"size": [48, 48], "material": {"technique": "gooch"}}
# Factors that put no 8-bit value exactly halfway between two steps (k * 0.5 would: a tie that
# the fused and unfused paths may round apart).
half = {"technique": "tint", "params": {"factor": [0.6, 0.8, 0.6]}}
area = {"shape": "rect", "rect": [0.0, 0.0, 0.5, 1.0], "value": 1, "effect": "tint"}
chains = {
    "plain": [],
    "alone": [{"technique": "tint"}],
    "chain": [{"technique": "grayscale"}, half],
    "stencil": [{"technique": "stencil", "params": {"areas": [area]}}],
}
out, passes = {}, {}
for name, post in chains.items():
    preset = Preset.model_validate({**base, "post": post})
    frame = renderer.render(preset)
    out[name] = frame.pixels
    passes[name] = [p["name"] for p in frame.passes]
chain = Preset.model_validate({**base, "post": chains["chain"]})
out["unfused"] = renderer.render(chain, keep=available_targets(chain)[4:]).pixels
out["grayscale"] = renderer.render(chain, target="grayscale").pixels
np.savez(tmp / "frames.npz", **out)
print(json.dumps(passes))
"""


def test_an_effect_declared_in_a_temporary_module_renders_alone_fused_and_in_an_area(tmp_path):
    shutil.copytree(REPO_ROOT / "shaders", tmp_path / "shaders")
    (tmp_path / "shaders" / "post" / "tint.glsl").write_text(TINT_GLSL)
    passes = run_script(SCRIPT, str(tmp_path))
    frames = np.load(tmp_path / "frames.npz")
    plain = frames["plain"].astype(np.float64)
    factor = np.array([1.0, 0.5, 0.25])

    # Alone: the plain frame scaled, as an 8-bit target stores it.
    assert "tint" in passes["alone"]
    alone = frames["alone"].astype(np.float64)
    assert np.abs(alone - np.round(plain * factor)).max() <= 1
    assert np.abs(alone - plain).max() > 50  # the effect did something

    # Fused after black & white: one pass for both, the same pixels as the unfused chain.
    assert [p for p in passes["chain"] if "tint" in p or "grayscale" in p] == ["grayscale+tint"]
    assert np.array_equal(frames["chain"], frames["unfused"])
    expected = np.round(frames["grayscale"].astype(np.float64) * np.array([0.6, 0.8, 0.6]))
    assert np.abs(frames["chain"].astype(np.float64) - expected).max() <= 1

    # A stencil area (the left half): tinted inside, untouched outside.
    inside, outside = frames["stencil"][:, :20], frames["stencil"][:, 28:]
    assert np.abs(inside.astype(np.float64) - np.round(plain[:, :20] * factor)).max() <= 1
    assert np.array_equal(outside, frames["plain"][:, 28:])
