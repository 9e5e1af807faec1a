"""Techniques' plans (plan.py) lowered into frame graph nodes (graph.py) with their whole state.

A technique says what it draws in its own terms: a material's scene pass, layers of mesh draws,
full-screen passes reading ``IMAGE`` (the image so far), stencil groups. ``GraphBuilder``
makes each of them a node: ``IMAGE`` becomes the name of the target that holds the image at
that point, every draw gets a complete ``GLState`` (its depth test, writes, culling, offset and
stencil test, everything else off), every target a complete description (format, samples,
depth). Nothing is left for the executor to infer from what ran before.

The base nodes every frame may have come first: ``color`` (the scene pass), ``gbuffer`` (view
normal and linear depth, float) and ``depth`` (the inspector's view of it); the executor runs
only those that the asked target depends on.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .camera import CameraMatrices
from .graph import (
    DTYPE_BYTES,
    PREMULTIPLIED_OVER,
    Attached,
    Clear,
    Draw,
    Dtype,
    FrameGraph,
    GLState,
    Node,
    StencilState,
    TargetDesc,
    TargetInfo,
)
from .plan import (
    GBUFFER,
    GBUFFER_OUTPUT,
    IMAGE,
    LayerPass,
    MaterialPlan,
    MeshDraw,
    Pass,
    ProgramSpec,
    ScreenPass,
)

GBUFFER_PROGRAM = ProgramSpec("scene/mesh.vert", "gbuffer/normal_depth.frag")
SHOW_DEPTH_PROGRAM = ProgramSpec("post/fullscreen.vert", "post/show_depth.frag")
COMPOSITE_PROGRAM = ProgramSpec("post/fullscreen.vert", "post/layer_over.frag")
SCENE_STATE = GLState(depth_test=True, depth_func="<", depth_write=True)


@dataclass
class GraphBuilder:
    width: int
    height: int
    samples: int
    scene_dtype: Dtype = "f1"
    nodes: list[Node] = field(default_factory=list)
    image: str = "color"
    asked: frozenset[str] = frozenset()  # targets the caller wants: each keeps its own node
    folded: set[str] = field(default_factory=set)  # targets drawn inside another's node
    texture_barrier: bool = False  # the context can read and write a texture in one draw
    edited: frozenset[str] = frozenset()  # shader files the preset overrides or redirects
    # In-place stencil nodes, each with the node to use instead if its source turns out to be
    # read later or asked for (known only when the graph is complete: finish).
    _in_place: list[tuple[Node, Node]] = field(default_factory=list)

    def desc(self, **kw: object) -> TargetDesc:
        return TargetDesc(self.width, self.height, **kw)  # type: ignore[arg-type]

    def image_dtype(self, wanted: Dtype) -> Dtype:
        """The format of a pass that writes the image: what the pass asks for, but never less
        than the scene's own (an HDR frame keeps values over 1 until a tone mapper maps them)."""
        return self.scene_dtype if wanted == "f1" and self.scene_dtype != "f1" else wanted

    # -- the base nodes ---------------------------------------------------------------------

    def scene(self, material: MaterialPlan, background: tuple[float, float, float]) -> None:
        draw = Draw(
            material.program,
            "mesh",
            uniforms=dict(material.uniforms),
            textures=dict(material.textures),
            state=SCENE_STATE,
        )
        desc = self.desc(dtype=self.scene_dtype, samples=self.samples, depth="own")
        self.nodes.append(Node("color", desc, [draw], Clear((*background, 1.0), depth=1.0)))

    def gbuffer(self) -> None:
        """Normal (RGB) and linear depth (A) in one float target, the lecture's layout."""
        draw = Draw(GBUFFER_PROGRAM, "mesh", state=SCENE_STATE)
        desc = self.desc(dtype="f4", depth="own")
        self.nodes.append(Node(GBUFFER, desc, [draw], Clear((0.5, 0.5, 1.0, 1.0), depth=1.0)))

    def show_depth(self, cam: CameraMatrices) -> None:
        # Meshes are normalised to the unit sphere at the origin: stretch grey over its depths.
        centre = float(np.dot(-cam.eye, cam.forward))
        span = cam.far - cam.near
        lo, hi = ((centre - 1.05 - cam.near) / span, (centre + 1.05 - cam.near) / span)
        draw = Draw(
            SHOW_DEPTH_PROGRAM,
            inputs={"u_gbuffer": GBUFFER},
            uniforms={"u_depth_range": (max(lo, 0.0), hi)},
        )
        self.nodes.append(Node("depth", self.desc(), [draw]))

    # -- techniques' passes -----------------------------------------------------------------

    def add(self, passes: list[Pass]) -> None:
        """Lower one technique entry's passes, in order. Consecutive full-screen passes of one
        name drawn through a stencil are one node: a stencil group's image, built by several
        draws each with its own stencil test.

        A stencil group's marks make a target of their own (its colour shows the areas) only
        when it is read or asked for; otherwise they are the first draws of the group's image
        node, writing the stencil alone: one target and one clear fewer."""
        groups: dict[str, str] = {}  # stencil group -> the target holding its stencil buffer
        self._marks: dict[str, list[Draw]] = {}  # group -> marks to draw first in its image
        read = {v for p in passes if isinstance(p, ScreenPass) for v in p.inputs.values()}
        i = 0
        while i < len(passes):
            step = passes[i]
            if isinstance(step, LayerPass):
                self._layer(step)
                i += 1
                continue
            run = [step]
            if step.stencil is not None:
                while (
                    i + len(run) < len(passes)
                    and isinstance(nxt := passes[i + len(run)], ScreenPass)
                    and nxt.stencil is not None
                    and nxt.name == step.name
                ):
                    run.append(nxt)
            self._screen(run, groups, read)
            i += len(run)

    def _inputs(self, inputs: dict[str, str]) -> dict[str, str]:
        return {k: self.image if v == IMAGE else v for k, v in inputs.items()}

    def _layer(self, layer: LayerPass) -> None:
        shared = layer.depth == "scene"
        scene = self.nodes[0] if self.nodes and self.nodes[0].target == "color" else None
        if (
            shared
            and layer.composite
            and scene is not None
            and self.image == "color"
            and not ({"color", layer.name} & self.asked)
        ):
            # Nobody asks for the scene alone or for the layer: the ink is drawn straight into
            # the scene's (multisampled) target, blended source-over per sample, instead of into
            # a layer of its own that is then resolved and laid over the image: one target, one
            # clear, one resolve and one full-screen pass fewer. The image stays 'color'.
            over = GLState(blend=PREMULTIPLIED_OVER)
            for d in layer.draws:
                draw = self._mesh_draw(d, True)
                scene.draws.append(replace(draw, state=replace(draw.state, blend=over.blend)))
            scene.timer_name = f"{scene.timer_name or scene.target}+{layer.name}"
            self.folded.add(layer.name)
            return
        desc = self.desc(
            samples=self.samples,
            depth="share" if shared else "own",
            share_depth="color" if shared else None,
        )
        draws = [self._mesh_draw(d, shared) for d in layer.draws]
        clear = Clear(depth=None if shared else 1.0)
        self.nodes.append(Node(layer.name, desc, draws, clear, over_white=True))
        if layer.composite:
            over = Draw(COMPOSITE_PROGRAM, inputs={"u_image": self.image, "u_layer": layer.name})
            name = f"composite:{layer.name}"
            desc = self.desc(dtype=self.image_dtype("f1"))
            self.nodes.append(Node(name, desc, [over], timer_name=layer.name))
            self.image = name

    @staticmethod
    def _mesh_draw(draw: MeshDraw, shared_depth: bool) -> Draw:
        state = GLState(
            depth_test=draw.depth_test,
            depth_func="<=",
            # A layer on the scene's depth buffer never writes it: a later layer still sees
            # the surface, not earlier ink.
            depth_write=draw.depth_write and not shared_depth,
            cull=draw.cull,
            polygon_offset=draw.polygon_offset,
            color_mask=(draw.color_write,) * 4,
        )
        return Draw(
            draw.program,
            draw.geometry,
            uniforms=dict(draw.uniforms),
            textures=dict(draw.textures),
            state=state,
            crease_angle=draw.crease_angle,
            view_cull=draw.view_cull,
        )

    def _screen(self, run: list[ScreenPass], groups: dict[str, str], read: set[str]) -> None:
        """One node for a run of screen passes into one target: a plain pass, a stencil
        group's marks, the group's image with its marks folded in, or an effect sharing the
        group's stencil."""
        first = run[0]
        advances = any(p.advances for p in run)
        dtype = self.image_dtype(first.dtype) if advances else first.dtype
        if advances and first.stencil is not None:  # a group stores its widest effect's format
            dtype = max((self.image_dtype(p.dtype) for p in run), key=DTYPE_BYTES.__getitem__)
        draws = [self._screen_draw(p) for p in run]
        if first.stencil is None:
            node: Node | None = self._plain_node(first, draws, dtype)
        elif any(p.stencil and p.stencil.op == "mark" for p in run):
            node = self._mark_node(first, draws, dtype, groups, read)
        elif first.stencil.group in self._marks:
            node = self._marked_image_node(run, draws, dtype)
        else:
            node = self._stencil_effect_node(first, draws, dtype, groups)
        if node is None:  # folded into a later node
            return
        self.nodes.append(node)
        if advances:
            self.image = first.name

    def _screen_draw(self, p: ScreenPass) -> Draw:
        return Draw(
            p.program,
            "blit" if p.blit else "screen",
            uniforms=dict(p.uniforms),
            inputs=self._inputs(p.inputs),
            textures=dict(p.textures),
            rect_inputs=p.rect_inputs,
            state=GLState(
                stencil=StencilState(p.stencil.op, p.stencil.ref) if p.stencil else None,
                scissor=p.scissor,
            ),
        )

    @staticmethod
    def _covers(first: ScreenPass) -> bool:
        """A blit of the whole image first leaves no colour to clear."""
        return first.blit and first.scissor is None

    def _plain_node(self, first: ScreenPass, draws: list[Draw], dtype: Dtype) -> Node:
        desc = self.desc(dtype=dtype, outputs=first.outputs)
        clear = None if self._covers(first) else Clear()
        return Node(first.name, desc, draws, clear, timer_name=first.timer_name)

    def _mark_node(
        self,
        first: ScreenPass,
        draws: list[Draw],
        dtype: Dtype,
        groups: dict[str, str],
        read: set[str],
    ) -> Node | None:
        """The marks of a stencil group: a target of their own where someone reads it (the
        mask view), else kept to be drawn first by the group's image node (None)."""
        assert first.stencil is not None
        if first.name not in read and first.name not in self.asked:
            # Nobody looks at the marks' colour: the group's image node draws them.
            masked = GLState(color_mask=(False,) * 4)
            self._marks[first.stencil.group] = [
                replace(d, state=replace(d.state, color_mask=masked.color_mask)) for d in draws
            ]
            self.folded.add(first.name)
            return None
        groups[first.stencil.group] = first.name
        desc = self.desc(dtype=dtype, depth="stencil")
        clear = Clear(stencil=0)  # a mark target's alpha holds the value: 0 unmarked
        return Node(first.name, desc, draws, clear, timer_name=first.timer_name)

    def _marked_image_node(self, run: list[ScreenPass], draws: list[Draw], dtype: Dtype) -> Node:
        """A stencil group's image with its folded marks drawn first; where the effects read
        only their own pixel and the driver has texture barriers, drawn into the image itself
        (with a fallback that copies, chosen in ``finish``)."""
        first = run[0]
        assert first.stencil is not None
        marks = self._marks.pop(first.stencil.group)
        draws = [*marks, *draws]
        desc = self.desc(dtype=dtype, depth="stencil")
        whole = self._covers(first)
        clear = Clear(color=None if whole else (0.0, 0.0, 0.0, 1.0), stencil=0)
        fallback = Node(first.name, desc, draws, clear, timer_name=first.timer_name)
        if not (
            self.texture_barrier
            and whole
            and all(p.per_pixel for p in run[1:])
            and all(not p.rect_inputs for p in run[1:])
            and first.inputs.get("u_image") == IMAGE
        ):
            return fallback
        # The effects read only their own pixel: draw them into the image itself (marks first,
        # stencil only) instead of into a copy of it.
        effects = [replace(d, feedback=True) for d in draws[len(marks) + 1 :]]
        node = Node(first.name, desc, [*marks, *effects], Clear(color=None, stencil=0),
                    timer_name=first.timer_name, in_place=self.image)  # fmt: skip
        self._in_place.append((node, fallback))
        return node

    def _stencil_effect_node(
        self, first: ScreenPass, draws: list[Draw], dtype: Dtype, groups: dict[str, str]
    ) -> Node:
        """An effect through the stencil of a group whose marks have a target of their own:
        it shares that target's depth-stencil buffer."""
        assert first.stencil is not None
        owner = groups.get(first.stencil.group)
        if owner is None:
            raise ValueError(f"{first.name}: stencil group {first.stencil.group!r} unmarked")
        desc = self.desc(dtype=dtype, depth="share", share_depth=owner)
        clear = None if self._covers(first) else Clear((0.0, 0.0, 0.0, 1.0))
        return Node(first.name, desc, draws, clear, timer_name=first.timer_name)

    def _graph(self, targets: list[TargetInfo]) -> FrameGraph:
        """The graph of the nodes so far: 'final' is the last image, 'normal' the G-buffer."""
        return FrameGraph(self.nodes, targets, {"final": self.image, "normal": GBUFFER})

    def _gbuffer_from_scene(self) -> None:
        """Where the frame needs both the scene and the G-buffer, the scene is single-sampled
        and its material is the project's own GLSL (which writes the G-buffer as a second
        output: MaterialPlan), the scene pass writes it: the G-buffer node's draw of the
        whole mesh is dropped, its target becomes the scene node's attached one. The same
        vertex stage and depth test, and the same function per fragment
        (gbuffer/normal_depth.glsl), so the same bytes as the draw of its own. A multisampled
        scene keeps the draw: its G-buffer is single-sampled, not a resolved one."""
        scene = self.nodes[0] if self.nodes and self.nodes[0].target == "color" else None
        at = next((i for i, n in enumerate(self.nodes) if n.target == GBUFFER), None)
        if scene is None or at is None or self.samples > 1:
            return
        first, *rest = scene.draws
        stages = {*first.program.files(), *GBUFFER_PROGRAM.files()}
        # An edit of a stage or of any library (one a material might include) runs as written.
        if any(f in stages or f.endswith(".glsl") for f in self.edited):
            return
        try:
            run = self._graph([]).needed(self.asked or {"final"})
        except KeyError:  # an unknown name: the renderer refuses it
            return
        if not {"color", GBUFFER} <= {t for n in run for t in n.makes()}:
            return
        gbuffer = self.nodes.pop(at)
        program = replace(first.program, defines=(*first.program.defines, GBUFFER_OUTPUT))
        scene.draws = [
            replace(first, program=program),  # every attachment (GLState.attachments None)
            # Ink folded into the scene (blended colour) leaves the G-buffer as the scene wrote it.
            *(replace(d, state=replace(d.state, attachments=(True, False))) for d in rest),
        ]
        assert gbuffer.clear is not None
        clear = replace(gbuffer.clear, depth=None)  # the scene's depth buffer, cleared by it
        scene.attached = Attached(GBUFFER, replace(gbuffer.desc, depth="none"), clear)
        scene.timer_name = f"{scene.timer_name or scene.target}+{GBUFFER}"

    def finish(self, targets: list[TargetInfo]) -> FrameGraph:
        """The graph of the nodes added, checked against the listed ``targets``: each is a
        node's, or ``folded`` (made inside another node: a folded mark or ink layer, a step of
        a fused chain, which no node holds)."""
        self._gbuffer_from_scene()
        for node, fallback in self._in_place:
            at = self.nodes.index(node)
            later = {r for n in self.nodes[at + 1 :] for r in n.reads()}
            source = next(n for n in self.nodes[:at][::-1] if n.target == node.in_place)
            if (
                node.in_place in self.asked
                or node.in_place in later
                or source.desc.dtype != node.desc.dtype
                or source.desc.outputs != 1
            ):
                self.nodes[at] = fallback
        graph = self._graph(targets)
        made = {t for n in self.nodes for t in n.makes()} | self.folded
        missing = [t.name for t in targets if graph.node_of(t.name) not in made]
        if missing:  # a technique bug (tested over every technique's switches)
            raise RuntimeError(f"no pass makes the listed target(s) {', '.join(missing)}")
        return graph
