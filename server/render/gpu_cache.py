"""GL objects cached by content: programs, mesh buffers, textures (render targets are pooled
by description in target_pool.py).

Keys are hashes of what the object is made from (assembled GLSL text, mesh digest and normal
mode, texel bytes, size and format), so a changed parameter that is only a uniform finds every
object already built. Counters tell the caller what a render had to build (tests assert on them).
"""

from __future__ import annotations

import hashlib
import itertools
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import moderngl
import numpy as np

from . import raw_gl
from .binding import ProgramInfo
from .meshes import disk_cache
from .meshes.geometry import VERTEX_ATTRIBUTES, VERTEX_FORMAT, prepare, row_layout
from .meshes.mesh import MeshData
from .plan import GBUFFER_OUTPUT, GBUFFER_OUTPUT_NAME, ProgramSpec, TextureSpec
from .shader_errors import ShaderBuildError, ShaderError, parse_log
from .shader_source import AssembledSource, ShaderFiles, assemble


class LRU:
    """A small LRU of GL objects that releases what it evicts."""

    def __init__(self, capacity: int) -> None:
        self.capacity = capacity
        self.items: OrderedDict[Any, Any] = OrderedDict()

    def get(self, key: Any) -> Any | None:
        value = self.items.get(key)
        if value is not None:
            self.items.move_to_end(key)
        return value

    def put(self, key: Any, value: Any) -> Any:
        self.items[key] = value
        while len(self.items) > self.capacity:
            _release(self.items.popitem(last=False)[1])
        return value

    def clear(self) -> None:
        for value in self.items.values():
            _release(value)
        self.items.clear()


def _release(value: Any) -> None:
    for obj in value if isinstance(value, tuple) else (value,):
        release = getattr(obj, "release", None)
        if release is not None:
            release()


@dataclass
class CacheStats:
    programs_compiled: int = 0
    meshes_uploaded: int = 0
    textures_uploaded: int = 0
    framebuffers_created: int = 0

    def snapshot(self) -> dict[str, int]:
        return dict(self.__dict__)


@dataclass
class MeshBuffer:
    """Geometry on the GPU: vertex rows in ``fmt`` (one attribute name per part) and, for the
    shaded mesh, the uint32 indices that draw its triangles (``ibo`` None: draw rows in order).

    ``indices`` keeps the CPU copy of an indexed rows buffer's indices (``row_count`` rows),
    for the draws that pick a subset of its triangles per view (render/meshes/view_cull.py);
    ``subset`` is that subset: a buffer on the same rows with an index buffer of its own,
    rewritten each time; ``cpu`` what those draws derive from the buffer, once."""

    vbo: moderngl.Buffer
    ibo: moderngl.Buffer | None
    index_count: int
    key: str
    fmt: str = VERTEX_FORMAT
    attributes: tuple[str, ...] = VERTEX_ATTRIBUTES
    indices: np.ndarray | None = None
    row_count: int = 0
    subset: MeshBuffer | None = None
    owns_rows: bool = True
    cpu: dict[str, Any] = field(default_factory=dict)

    def release(self) -> None:
        if self.owns_rows:
            self.vbo.release()
        if self.ibo is not None:
            self.ibo.release()
        if self.subset is not None:
            self.subset.release()


NO_GBUFFER = (
    "the scene pass writes the G-buffer from this material (a single-sampled frame that reads "
    "it): its main() must end with write_gbuffer(v_normal, v_view_depth), from "
    '#include "gbuffer/output.glsl"'
)
STAGES = (
    ("vertex", "vertex_shader"),
    ("geometry", "geometry_shader"),
    ("fragment", "fragment_shader"),
)


class GpuCache:
    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._serials = itertools.count(1)
        self.stats = CacheStats()
        self.programs = LRU(64)
        # (spec, overrides) -> (program key, the stamps of the files it was assembled from)
        self._assembled: dict[tuple[object, str], tuple[str, tuple]] = {}
        self.buffers = LRU(16)
        self.vaos = LRU(64)
        self.textures = LRU(64)

    def serial(self, obj: Any) -> int:
        """A number for a GL object that no later object gets: keys of things built on it (a
        VAO on a program, a framebuffer on a depth buffer) must not match a new object that the
        driver gave a released one's name (GL names are reused; Mesa's seldom, NVIDIA's often).
        moderngl objects keep it in ``extra``; ours in an attribute."""
        slot = "extra" if hasattr(obj, "extra") else "serial"
        value = getattr(obj, slot, None)
        if value is None:
            value = next(self._serials)
            setattr(obj, slot, value)
        return int(value)

    def program(self, spec: ProgramSpec, files: ShaderFiles) -> moderngl.Program:
        return self.program_info(spec, files).program

    def program_info(self, spec: ProgramSpec, files: ShaderFiles) -> ProgramInfo:
        """The linked program of ``spec`` (cached by its assembled text) and its uniforms'
        initial values, read before anyone sets them.

        Assembling the text (reading every file, resolving includes) costs more than a small
        draw, so which text a spec gave is remembered with the stamps of the files it read:
        while the overrides are the same and no file changed on disk, it is that program."""
        memo = (spec, files.signature())
        known = self._assembled.get(memo)
        if known is not None:
            key, stamps = known
            if all(files.stamp(path) == stamp for path, stamp in stamps):
                cached = self.programs.get(key)
                if cached is not None:
                    return cached
        defines = dict(spec.defines)
        sources: dict[str, AssembledSource] = {}
        for stage, _ in STAGES:
            path = getattr(spec, stage)
            if path:
                libraries = spec.libraries if stage == "fragment" else ()
                sources[stage] = assemble(files, files.stage(path), stage, defines, libraries)
        key = hashlib.sha256("\0".join(s.text for s in sources.values()).encode()).hexdigest()
        used = tuple(dict.fromkeys(f for src in sources.values() for f in src.files))
        self._assembled[memo] = (key, tuple((f, files.stamp(f)) for f in used))
        while len(self._assembled) > 4 * self.programs.capacity:
            self._assembled.pop(next(iter(self._assembled)))
        cached = self.programs.get(key)
        if cached is not None:
            return cached
        try:
            program = self.ctx.program(
                **{kw: sources[stage].text for stage, kw in STAGES if stage in sources}
            )
        except moderngl.Error as exc:
            raise ShaderBuildError(parse_log(str(exc), sources)) from None
        if GBUFFER_OUTPUT in spec.defines and (
            raw_gl.frag_data_location(program.glo, GBUFFER_OUTPUT_NAME) != 1
        ):
            # A project material changed on disk without its write_gbuffer() call: the frame
            # would get a G-buffer of cleared texels without a word.
            program.release()
            raise ShaderBuildError([ShaderError(spec.fragment, None, "fragment", NO_GBUFFER)])
        self.stats.programs_compiled += 1
        return self.programs.put(key, ProgramInfo.read(program, used))

    def mesh_buffer(self, mesh: MeshData, normals: str, crease_angle: float) -> MeshBuffer:
        key = f"{mesh.digest()}:{normals}:{crease_angle if normals == 'auto' else ''}"
        cached = self.buffers.get(key)
        if cached is not None:
            return cached
        vertices, indices = self.mesh_arrays(mesh, normals, crease_angle)
        self.stats.meshes_uploaded += 1
        fmt, attributes = row_layout(mesh)
        buffer = MeshBuffer(
            self.ctx.buffer(vertices.tobytes()),
            self.ctx.buffer(indices.tobytes()),
            len(indices),
            key,
            fmt,
            attributes,
            row_count=len(vertices),
        )
        return self.buffers.put(key, buffer)

    @staticmethod
    def mesh_arrays(mesh: MeshData, normals: str, crease_angle: float) -> tuple[np.ndarray, ...]:
        """The shaded mesh's (vertex rows, indices) on the CPU, as ``mesh_buffer`` uploads them
        (not kept with the buffer: only a draw that culls per view needs them again)."""
        # Prepared arrays outlive this worker on disk (see disk_cache.py); the GPU copy does not.
        store = disk_cache.active()
        disk_key = store.key(mesh, normals, crease_angle) if store else ""
        arrays = store.get(disk_key) if store else None
        if arrays is None:
            arrays = prepare(mesh, normals, crease_angle)
            if store:
                store.put(disk_key, *arrays)
        return arrays

    def subset(self, buffer: MeshBuffer, indices: np.ndarray) -> MeshBuffer:
        """``buffer``'s rows drawn through ``indices`` (uint32, chosen per view): an index
        buffer of its own, overwritten on every call and grown (a new one) when too small."""
        data = np.ascontiguousarray(indices, dtype=np.uint32)
        sub = buffer.subset
        if sub is None or sub.ibo is None or sub.ibo.size < data.nbytes:
            if sub is not None:
                sub.release()
            size = max(data.nbytes, 4 * buffer.index_count)
            ibo = self.ctx.buffer(reserve=max(size, 4))
            key = f"{buffer.key}:subset:{self.serial(ibo)}"  # its VAOs are this ibo's
            sub = buffer.subset = MeshBuffer(
                buffer.vbo, ibo, 0, key, buffer.fmt, buffer.attributes, owns_rows=False
            )
        if len(data):
            assert sub.ibo is not None
            sub.ibo.write(data.tobytes())
        sub.index_count = len(data)
        return sub

    def vao(self, program: moderngl.Program, buffer: MeshBuffer) -> moderngl.VertexArray:
        key = (self.serial(program), buffer.key)
        cached = self.vaos.get(key)
        if cached is not None:
            return cached
        # Attributes a shader does not use are optimised away; skip them with padding.
        fmt, names = [], []
        for part, name in zip(buffer.fmt.split(), buffer.attributes, strict=True):
            if name in program:
                fmt.append(part)
                names.append(name)
            else:
                fmt.append(f"{int(part[:-1]) * 4}x")  # 'Nf' is N four-byte floats
        content = [(buffer.vbo, " ".join(fmt), *names)]
        vao = self.ctx.vertex_array(program, content, index_buffer=buffer.ibo, index_element_size=4)
        return self.vaos.put(key, vao)

    def rows_buffer(
        self,
        key: str,
        make_rows: Callable[[], np.ndarray | tuple[np.ndarray, np.ndarray]],
        fmt: str,
        attributes: tuple[str, ...],
    ) -> MeshBuffer:
        """Float32 rows (edge lines, expanded faces) built once per ``key``; ``make_rows`` may
        return (rows, uint32 indices) for an indexed draw."""
        cached = self.buffers.get(key)
        if cached is not None:
            return cached
        made = make_rows()
        rows, indices = made if isinstance(made, tuple) else (made, None)
        rows = np.ascontiguousarray(rows, dtype=np.float32)
        self.stats.meshes_uploaded += 1
        # A zero-size buffer is a GL error: one dummy row, drawn zero times.
        row_bytes = 4 * sum(int(p[:-1]) for p in fmt.split())
        vbo = self.ctx.buffer(rows.tobytes() if len(rows) else bytes(row_bytes))
        if indices is None:
            buffer = MeshBuffer(vbo, None, len(rows), key, fmt, attributes)
        else:
            idx = np.ascontiguousarray(indices, dtype=np.uint32)
            ibo = self.ctx.buffer(idx.tobytes() if len(idx) else bytes(4))
            buffer = MeshBuffer(
                vbo, ibo, len(idx), key, fmt, attributes, indices=idx, row_count=len(rows)
            )
        return self.buffers.put(key, buffer)

    def texture(self, spec: TextureSpec) -> moderngl.Texture | moderngl.TextureArray:
        key = spec.digest()
        cached = self.textures.get(key)
        if cached is not None:
            return cached
        h, w, c = spec.size()
        tex: moderngl.Texture | moderngl.TextureArray
        if spec.layers is None:
            tex = self.ctx.texture((w, h), c, spec.data.tobytes(), alignment=1)
        else:
            tex = self.ctx.texture_array((w, h, spec.layers), c, spec.data.tobytes(), alignment=1)
        gl_filter = moderngl.NEAREST if spec.filter == "nearest" else moderngl.LINEAR
        tex.filter = (gl_filter, gl_filter)
        if spec.levels:  # the caller's own levels, not generated ones (TextureSpec)
            tex.build_mipmaps(0, len(spec.levels))
            for i, level in enumerate(spec.levels, start=1):
                if isinstance(tex, moderngl.TextureArray):  # moderngl writes level 0 only
                    size = (level.shape[1], level.shape[0] // spec.layers, spec.layers)
                    unit = self.ctx.default_texture_unit
                    raw_gl.write_array_level(tex.glo, unit, i, size, c, level.tobytes())
                else:
                    tex.write(level.tobytes(), level=i, alignment=1)
            mip = (
                moderngl.NEAREST_MIPMAP_NEAREST
                if spec.filter == "nearest"
                else moderngl.LINEAR_MIPMAP_LINEAR
            )
            tex.filter = (mip, gl_filter)
        tex.repeat_x = tex.repeat_y = spec.wrap == "repeat"
        self.stats.textures_uploaded += 1
        return self.textures.put(key, tex)

    def release(self) -> None:
        for lru in (self.vaos, self.programs, self.buffers, self.textures):
            lru.clear()
