"""What a technique asks the render core to draw, as plain data (no GL here).

Techniques return these; ``lowering.py`` turns them into frame graph nodes with their whole
state (graph.py), which the executor runs, turning each into GL objects cached by content hash,
so a parameter that is only a uniform never recompiles or re-uploads anything. The render core
never imports the techniques: ``server/pipeline.py`` builds a preset's graph.

Passes read and write render targets by name. ``IMAGE`` is the image so far (the scene pass's
``color`` at first); a pass that ``advances`` replaces it, so the last one is ``final``.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:  # numpy is the worker's: the web process imports this module without it
    import numpy as np

Filter = Literal["nearest", "linear"]
Wrap = Literal["clamp", "repeat"]
UniformValue = float | int | bool | tuple[float, ...] | list[tuple[float, ...]] | list[float]


@dataclass(frozen=True)
class ProgramSpec:
    """A program by its stage files (paths under shaders/) and injected defines."""

    vertex: str
    fragment: str
    geometry: str | None = None
    defines: tuple[tuple[str, str], ...] = ()
    # Library files included into the fragment stage before its own text, as if it began with
    # their #include lines: a fused post pass's effects (render/fusion.py).
    libraries: tuple[str, ...] = ()

    def files(self) -> list[str]:
        return [p for p in (self.vertex, self.geometry, self.fragment) if p]


@dataclass(frozen=True)
class TextureSpec:
    """Texture content: (H, W, C) uint8 with C in 1..4; a 1D ramp is (1, W, C).

    ``levels``: the mipmap levels below ``data`` as the caller drew them (level 1, 2, …, each
    half the size of the one above, same channels), uploaded as they are rather than made by
    glGenerateMipmap (a tonal art map keeps its strokes' width in texels at every level); the
    texture is then sampled between levels (``filter`` linear: trilinear) and ends at the last
    one given (GL_TEXTURE_MAX_LEVEL).

    ``layers``: a 2D texture array (``sampler2DArray``) of that many layers, stacked top to
    bottom in ``data`` (and in each level): (layers * H, W, C)."""

    data: np.ndarray
    filter: Filter = "nearest"
    wrap: Wrap = "clamp"
    levels: tuple[np.ndarray, ...] = ()
    layers: int | None = None
    _digest: list[str] = field(default_factory=list, repr=False, compare=False)

    def __post_init__(self) -> None:
        d = self.data
        if d.dtype.name != "uint8" or d.ndim != 3 or not 1 <= d.shape[2] <= 4:
            raise ValueError(f"texture data must be (H, W, 1..4) uint8, got {self.data.shape}")
        n = self.layers or 1
        if d.shape[0] % n:
            raise ValueError(f"{n} layers do not divide the texture's {d.shape[0]} rows")
        h, w, c = self.size()
        for i, level in enumerate(self.levels, start=1):
            want = (n * max(1, h >> i), max(1, w >> i), c)
            if level.dtype.name != "uint8" or level.shape != want:
                raise ValueError(f"mip level {i} must be {want} uint8, got {level.shape}")

    def size(self) -> tuple[int, int, int]:
        """(H, W, C) of one layer."""
        rows, w, c = self.data.shape
        return rows // (self.layers or 1), w, c

    def digest(self) -> str:
        if not self._digest:
            h = hashlib.sha256(self.data.tobytes())  # C order whatever the array's layout
            for level in self.levels:
                h.update(level.tobytes())
            shape = f"{self.data.shape}{self.layers}"
            h.update(f"{shape}{self.filter}{self.wrap}{len(self.levels)}".encode())
            self._digest.append(h.hexdigest()[:32])
        return self._digest[0]


@dataclass
class MaterialPlan:
    """The scene pass of a material technique: its program, uniforms and textures.

    Its vertex stage is scene/mesh.vert and its fragment stage ends with write_gbuffer()
    (shaders/gbuffer/output.glsl): compiled with GBUFFER_OUTPUT it writes the G-buffer at
    location 1, which a single-sampled frame then needs no draw of its own for (lowering.py;
    a program built so without that output is refused when it links, gpu_cache.py)."""

    program: ProgramSpec
    uniforms: dict[str, UniformValue] = field(default_factory=dict)
    textures: dict[str, TextureSpec] = field(default_factory=dict)
    # Passes after the scene pass, none advancing the image, named as the technique's
    # ``targets``: views for the inspector (hatching's tonal art map), drawn when asked for.
    passes: list[Pass] = field(default_factory=list)


# The define a material's fragment stage is built with to write the G-buffer (above), and the
# output it then has at location 1 (shaders/gbuffer/output.glsl; checked when it links).
GBUFFER_OUTPUT = ("GBUFFER_OUTPUT", "1")
GBUFFER_OUTPUT_NAME = "out_normal_depth"


def ramp_texture(colors: np.ndarray, filter: Filter = "nearest") -> TextureSpec:
    """A 1D ramp texture from (W, 3|4) colours in 0..1."""
    import numpy as np

    data = np.clip(np.round(np.asarray(colors, dtype=np.float64) * 255.0), 0, 255)
    return TextureSpec(data.astype(np.uint8)[None, :, :], filter=filter)


# -- scene knowledge a builder may use (no GL) -------------------------------------------------


@dataclass(frozen=True)
class SceneInfo:
    """What a builder may know of the scene without GL: lights, output size, time, where
    user-supplied images live (tone maps, ramps: named from textures_dir or uploaded), and
    whether the scene target is float (``hdr``: a pass may then keep values above 1)."""

    light_count: int
    width: int
    height: int
    time: float = 0.0
    textures_dir: Path | None = None
    uploads_dir: Path | None = None
    samples: int = 1
    hdr: bool = False
    # Whether the context can read and write one texture in a draw (glTextureBarrier, GL 4.5):
    # a stencil's per-pixel effects then draw into the image in place.
    texture_barrier: bool = False
    # How the driver stores a half float (render/store_rounding.py): what a fused post pass
    # rounds like between its effects on an rgba16f frame.
    half_rounding: Literal["nearest", "zero"] = "nearest"


# -- passes after the scene pass ---------------------------------------------------------------

# Every frame's targets, before any pass's own: the result, the scene pass, the G-buffer's views.
BASE_TARGETS = ("final", "color", "normal", "depth")
IMAGE = "@image"  # as an input: the image so far
GBUFFER = "gbuffer"  # normal (RGB, n * 0.5 + 0.5, view space) and linear depth (A), float
Geometry = Literal["mesh", "smooth_mesh", "edge_lines", "expansion"]
Cull = Literal["none", "front", "back"]
# Per-view culling on the CPU (render/meshes/view_cull.py), for a triangle geometry whose
# ink shows only near the silhouette: ``silhouette`` draws the triangles around the view's
# silhouette edges and a strip along each (moved geometry: expansion, the shell);
# ("grazing", t) only the faces where some corner's normal has |n·v| near or below t.
ViewCull = Literal["silhouette"] | tuple[Literal["grazing"], float]


@dataclass
class MeshDraw:
    """One draw of geometry derived from the scene's mesh, with its fixed-function state.

    geometry: ``mesh`` (the shaded mesh with the preset's normals), ``smooth_mesh`` (the same
    positions with smooth normals averaged per welded position: outline normals), ``edge_lines``
    (two vertices per edge with both face normals, GL_LINES) or ``expansion`` (faces with their
    face normal plus the quads that join neighbouring faces' offset copies).
    polygon_offset: (factor, units) as glPolygonOffset takes them; negative pulls toward the eye.
    """

    program: ProgramSpec
    geometry: Geometry = "mesh"
    uniforms: dict[str, UniformValue] = field(default_factory=dict)
    textures: dict[str, TextureSpec] = field(default_factory=dict)
    cull: Cull = "none"
    polygon_offset: tuple[float, float] = (0.0, 0.0)
    depth_test: bool = True
    depth_write: bool = True
    color_write: bool = True
    # edge_lines and expansion: the crease angle (degrees between face normals) that classifies.
    crease_angle: float = 60.0
    view_cull: ViewCull | None = None


@dataclass
class LayerPass:
    """Mesh draws into a fresh RGBA target (cleared to transparent), multisampled like the
    scene; with ``composite`` the layer is then blended over the image (source-over,
    premultiplied by its alpha) and the result becomes the image.

    depth: ``scene`` tests the draws against the scene pass's depth buffer (no depth writes):
    ink is hidden wherever the surface hides it without drawing the mesh again; ``own`` gives
    the layer a fresh depth buffer that its draws fill themselves."""

    name: str
    draws: list[MeshDraw]
    composite: bool = True
    depth: Literal["scene", "own"] = "scene"


@dataclass(frozen=True)
class StencilUse:
    """A ScreenPass drawn through a stencil buffer (raw GL, render/raw_gl.py) that the passes
    of one ``group`` share: ``mark`` writes ``ref`` wherever the program's fragments survive
    (it discards outside its area), ``equal`` draws only where the stencil equals ``ref``.
    Passes of a group with the same name draw into one colour target, so a copy pass and
    several effect passes build one image; ``clear`` clears that colour (and, marking, the
    stencil) first."""

    group: str
    ref: int
    op: Literal["mark", "equal"]
    clear: bool = False


@dataclass
class ScreenPass:
    """A full-screen program writing ``outputs`` colour attachments of a new target ``name``.

    inputs map sampler uniforms to target names (``IMAGE``, ``GBUFFER``, ``color`` or an
    earlier pass's name); ``advances`` makes the output the image. ``dtype`` f4 keeps signed or
    unbounded values (filter intermediates); the inspector shows such a target clamped to 0..1.
    """

    name: str
    program: ProgramSpec
    inputs: dict[str, str] = field(default_factory=dict)
    uniforms: dict[str, UniformValue] = field(default_factory=dict)
    textures: dict[str, TextureSpec] = field(default_factory=dict)
    dtype: Literal["f1", "f4"] = "f1"
    outputs: int = 1
    advances: bool = False
    # Samplers (keys of ``inputs``) read as GL_TEXTURE_RECTANGLE through sampler2DRect: the
    # input is copied into a rectangle texture by raw GL (render/raw_gl.py) and bound there.
    rect_inputs: tuple[str, ...] = ()
    stencil: StencilUse | None = None
    timer_name: str = ""  # the name its GPU time is reported under; its own name if empty
    # Draw only inside this box (x, y, width, height in pixels from the bottom-left): a
    # stencil area's bounding box, so a small area costs its size, not the screen's.
    scissor: tuple[int, int, int, int] | None = None
    # Copy the ``u_image`` input's pixels (a blit: no program runs, ``program`` is unused);
    # the stencil's copy of the image under its effects.
    blit: bool = False
    # It reads ``u_image`` only at its own pixel (a per-pixel effect): through a stencil it may
    # then draw into the image itself instead of a copy of it (lowering.py).
    per_pixel: bool = False


Pass = LayerPass | ScreenPass
