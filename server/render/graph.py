"""A frame as a graph of nodes, each with its whole state: plain data, no GL here.

``server/pipeline.py`` turns a preset into a ``FrameGraph`` (names resolved once, the image
chain made explicit, techniques' plans lowered); ``executor.py`` runs it. A node makes one
render target (and at most one ``attached`` target its draws write as a second output) by
clearing it and issuing draws; a draw carries everything GL needs for it: the
program, every uniform the plan gives, the inputs bound to its samplers, and a complete
``GLState``. The executor applies all of a draw's state before it draws and never restores
anything afterwards, so no draw can depend on what ran before it (three.js's passes set their
own state the same way; the stencil test is part of the state, as MaskPass makes it).

Targets are named. A name is read by later draws (``inputs``) or shares an earlier target's
depth buffer (``TargetDesc.share_depth``); the executor keeps a target alive until its last
reader has run, then hands its framebuffer to the next node with the same description
(Frostbite's transient aliasing), so a long chain needs memory for its widest step, not its
length.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass, field
from typing import Literal

from .plan import ProgramSpec, TextureSpec, UniformValue, ViewCull

Dtype = Literal["f1", "f2", "f4"]
DrawGeometry = Literal["mesh", "smooth_mesh", "edge_lines", "expansion", "screen", "blit"]
DepthFunc = Literal["<", "<=", ">", ">=", "==", "!=", "always", "never"]
DTYPE_BYTES = {"f1": 1, "f2": 2, "f4": 4}


@dataclass(frozen=True)
class StencilState:
    """The stencil test of a draw (raw GL: moderngl has no stencil API).

    ``mark``: always pass, write ``ref`` where a fragment survives; ``equal``: draw only where
    the stencil equals ``ref``, keep it."""

    op: Literal["mark", "equal"]
    ref: int


# Blend factors as GL numbers them (moderngl's names are these values; this module describes
# state and never imports moderngl).
BLEND_ONE = 1
BLEND_ONE_MINUS_SRC_ALPHA = 0x0303
# Premultiplied "over": what a layer drawn on top of the scene blends with.
PREMULTIPLIED_OVER = (BLEND_ONE, BLEND_ONE_MINUS_SRC_ALPHA)


@dataclass(frozen=True)
class GLState:
    """Every bit of fixed-function state a draw depends on. Defaults are a plain full-screen
    pass: nothing tested, nothing culled, nothing blended, every colour channel written."""

    depth_test: bool = False
    depth_func: DepthFunc = "<"
    depth_write: bool = False
    cull: Literal["none", "front", "back"] = "none"
    front_face: Literal["ccw", "cw"] = "ccw"
    polygon_offset: tuple[float, float] = (0.0, 0.0)
    # (source factor, destination factor) as GL enums (BLEND_ONE, ...), or None: no blending.
    blend: tuple[int, int] | None = None
    color_mask: tuple[bool, bool, bool, bool] = (True, True, True, True)
    stencil: StencilState | None = None
    viewport: tuple[int, int, int, int] | None = None  # None: the whole target
    scissor: tuple[int, int, int, int] | None = None  # None: no scissor test
    # Per colour attachment of the target, whether the draw writes it (``color_mask`` there,
    # nothing elsewhere); None: every attachment.
    attachments: tuple[bool, ...] | None = None


@dataclass(frozen=True)
class TargetDesc:
    """What a node's target is made of. Two targets with equal descriptions can be one
    framebuffer at different times (the executor's pool keys by ``key()``).

    depth: ``none``; ``own`` a depth buffer of its own; ``stencil`` a depth-stencil buffer of
    its own (raw GL); ``share`` the depth (or depth-stencil) buffer of the target named
    ``share_depth``, drawn into but never cleared or released by this one."""

    width: int
    height: int
    dtype: Dtype = "f1"
    outputs: int = 1
    samples: int = 1
    depth: Literal["none", "own", "stencil", "share"] = "none"
    share_depth: str | None = None

    def bytes(self) -> int:
        """GPU memory this target takes (colour textures, depth, multisampled twin)."""
        pixels = self.width * self.height
        total = pixels * 4 * DTYPE_BYTES[self.dtype] * self.outputs
        if self.depth in ("own", "stencil"):
            total += pixels * 4 * (self.samples if self.samples > 1 else 1)
        if self.samples > 1:
            total += pixels * 4 * DTYPE_BYTES[self.dtype] * self.samples
            if self.depth == "own":
                total += pixels * 4  # the single-sampled depth beside the multisampled one
        return total


@dataclass
class Draw:
    """One draw call with its complete state.

    geometry: ``screen`` covers the target (the program's vertex stage says how: the lecture's
    two pixel-space triangles when it has ``in_position``, else one attribute-less triangle);
    ``blit`` copies the ``u_image`` input's colour instead (glBlitFramebuffer: only the
    viewport and scissor of the state apply, no program runs); the others are geometry
    derived from the scene's mesh (server/render/passes/mesh_draw.py).
    inputs map sampler uniforms to target names; a target with several colour outputs binds
    them as SAMPLER, SAMPLER_1, … ``rect_inputs`` are read as GL_TEXTURE_RECTANGLE.
    """

    program: ProgramSpec
    geometry: DrawGeometry = "screen"
    uniforms: dict[str, UniformValue] = field(default_factory=dict)
    inputs: dict[str, str] = field(default_factory=dict)
    textures: dict[str, TextureSpec] = field(default_factory=dict)
    rect_inputs: tuple[str, ...] = ()
    state: GLState = field(default_factory=GLState)
    crease_angle: float = 60.0  # edge_lines and expansion: the crease angle that classifies
    # It reads the texture it draws into, each pixel its own (glTextureBarrier before it).
    feedback: bool = False
    view_cull: ViewCull | None = None  # mesh geometry: draw only what this view needs (plan.py)


@dataclass(frozen=True)
class Clear:
    """What a node clears before its draws: each of colour, depth and stencil when given."""

    color: tuple[float, float, float, float] | None = (0.0, 0.0, 0.0, 0.0)
    depth: float | None = None
    stencil: int | None = None


@dataclass(frozen=True)
class Attached:
    """A target of its own that a node's draws write as their second colour attachment (the
    G-buffer as a second output of the scene pass): its description (single-sampled, no depth:
    the node's depth buffer tests for both) and what it is cleared to."""

    target: str
    desc: TargetDesc
    clear: Clear


@dataclass
class Node:
    """One target made by a clear and draws (a multisampled one is resolved after them);
    ``clear`` None: the first draw writes every pixel (a blit of the image).
    ``timer_name`` is the name its GPU time is reported under (X-Pass-Ms), the technique's target
    it belongs to; ``over_white``: an ink layer, transparent where there is no ink, shown over
    white when asked for."""

    target: str
    desc: TargetDesc
    draws: list[Draw]
    clear: Clear | None = Clear()
    timer_name: str = ""
    over_white: bool = False
    # Draw into this earlier target's texture (with a depth-stencil of its own) and take it
    # over under this node's name: no copy of it. Its only reader is this node, nobody asks for
    # it (lowering.py checks), and the draws that read it read each pixel only where they write.
    in_place: str | None = None
    # A second target the draws write at location 1 (a fragment output of that location).
    attached: Attached | None = None

    def makes(self) -> tuple[str, ...]:
        """The targets this node makes: its own, and the attached one."""
        return (self.target,) if self.attached is None else (self.target, self.attached.target)

    def reads(self) -> set[str]:
        names = {name for d in self.draws for name in d.inputs.values()}
        if self.desc.share_depth:
            names.add(self.desc.share_depth)
        if self.in_place:
            names.add(self.in_place)
        return names


@dataclass(frozen=True)
class TargetInfo:
    """A name the inspector and ``?target=`` can ask for, and what it shows."""

    name: str
    title: str


@dataclass
class FrameGraph:
    """The nodes of one frame, in order; the names that can be asked for; ``aliases`` maps an
    asked name to the node target holding it ('final': the last image, 'normal': the
    G-buffer)."""

    nodes: list[Node]
    targets: list[TargetInfo]
    aliases: dict[str, str] = field(default_factory=dict)

    def names(self) -> list[str]:
        return [t.name for t in self.targets]

    def node_of(self, name: str) -> str:
        return self.aliases.get(name, name)

    def node(self, target: str) -> Node:
        """The node that makes ``target`` (its own or its attached target)."""
        return next(n for n in reversed(self.nodes) if target in n.makes())

    def needed(self, names: Collection[str]) -> list[Node]:
        """The nodes that make the targets ``names`` (aliases resolved) and what they read, in
        graph order."""
        want = {self.node_of(n) for n in names}
        keep: list[Node] = []
        for node in reversed(self.nodes):
            made = set(node.makes())
            if made & want:
                keep.append(node)
                want -= made
                want |= node.reads()
        if want:
            raise KeyError(f"no node makes {', '.join(sorted(want))}")
        return keep[::-1]
