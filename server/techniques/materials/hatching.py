"""Real-time hatching with a tonal art map: tone by stroke density, the strokes on the surface.

Praun, Hoppe, Webb and Finkelstein, "Real-Time Hatching" (SIGGRAPH 2001): a tonal art map (TAM)
is one hatch image per tone, each with mipmap levels whose strokes keep their width in texels,
the strokes nested (every stroke of a lighter tone is in each darker one, and in each finer
level). The darkness ``x = 1 - t`` picks the tones, ``t = max(0, n·l)`` of the key light per
fragment, or (``tone_bands`` N) that cut into N bands as a cel ramp does, each at its centre
``(floor(t N) + 1/2) / N``:

- blend (Praun): ``s = x * tones``; the tones floor(s) and floor(s) + 1 (tone 0 is paper) are
  blended by fract(s); up to 8 tones packed four to an RGBA layer of a texture array, the
  layers overlapping by a tone so that the two are in one layer (the paper's six in two
  textures, which costs two lookups a pixel);
- threshold (Webb, Praun, Finkelstein and Hoppe, "Fine Tone Control in Hardware Hatching",
  NPAR 2002): one image per level holds, per texel, the darkness at which a stroke first inks
  it; a pixel is ink where ``x`` reaches it: crisp strokes, and a tone for every darkness.

The TAM is built from the parameters in the worker, deterministically (seeded), and cached
(hatching_tam.py). Texture coordinates are object space (the mesh pipeline keeps no UVs),
``scale`` tiles per unit, projected on the plane the object-space normal faces most (one lookup:
the strokes turn along the seams where that plane changes) or on all three, blended by the
normal (triplanar: no seams, three lookups, the strokes of two directions ghost into each other
where they blend): a stroke is fixed to the surface as the object moves. Ink is ``ink_color`` over
``paper_color``.
"""

from __future__ import annotations

import math
from functools import cache, lru_cache
from typing import TYPE_CHECKING, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ...render.image_refs import ImageError, ImageRef, ParameterError
from ...render.plan import MaterialPlan, ProgramSpec, ScreenPass, TextureSpec
from ...schema_types import Color, Float, Int, rgb
from ..base import SceneInfo, Technique
from ..registry import register
from ..schema_rules import active_when, bound, rules

if TYPE_CHECKING:  # imported where data is built, in the worker (techniques/__init__.py)
    import numpy as np

    from .hatching_tam import TamSpec

MODES = ("blend", "threshold")
# The inspector's view of the TAM: tones left to right, levels top to bottom.
TAM_TARGET = "hatching.tam"
MAX_TONES = 8


class HatchingParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    mode: Literal["blend", "threshold"] = Field(
        "blend",
        description="Praun 2001: blend the two nearest tones; Webb 2002: threshold per pixel",
    )
    tones: Int = Field(6, ge=2, le=MAX_TONES, description="Tone images in the TAM (paper aside)")
    tam_size: Literal[64, 128, 256, 512] = Field(
        256, description="TAM level 0 in texels; levels halve down to 32 (or 16 from 64)"
    )
    stroke_width: Float = Field(
        1.5, ge=0.5, le=6.0, description="Stroke width in texels, the same at every mip level"
    )
    length_min: Float = Field(0.3, gt=0.0, le=1.0, description="Shortest stroke, tile fraction")
    length_max: Float = Field(
        0.6,
        gt=0.0,
        le=1.0,
        description="Longest stroke, tile fraction",
        json_schema_extra=rules(bound("minimum", "length_min", message="at or above length min")),
    )
    angle: Float = Field(45.0, ge=-180.0, le=180.0, description="Stroke direction, degrees")
    jitter: Float = Field(8.0, ge=0.0, le=45.0, description="Random turn of each stroke, +- deg")
    cross_from: Int = Field(
        4,
        ge=1,
        le=MAX_TONES + 1,
        description="Tone (1 = lightest) from which strokes cross at angle + 90; past tones: never",
    )
    darkest: Float = Field(0.85, gt=0.0, le=1.0, description="Ink coverage of the darkest tone")
    seed: Int = Field(1, ge=0, le=2**31 - 1, description="Seed of the stroke placement")
    tone_bands: Int = Field(
        0,
        ge=0,
        le=16,
        description="0: the tone is max(0, n·l) as it is; N: cut into N bands first, as a "
        "cel ramp does, each hatched at its centre (cel-banded hatching)",
    )
    scale: Float = Field(1.0, gt=0.0, le=64.0, description="TAM tiles per object-space unit")
    projection: Literal["dominant", "blend", "uv"] = Field(
        "dominant",
        description="Object-space planes: the one the normal faces most (one lookup), or all "
        "three blended by the normal (three lookups); or uv: the mesh's texture coordinates "
        "(scale tiles per UV unit), the dominant plane on a mesh without them",
    )
    sharpness: Float = Field(
        4.0,
        ge=1.0,
        le=64.0,
        description="Blended planes: weights |n|^sharpness (higher: sharper)",
        json_schema_extra=active_when({"projection": "blend"}),
    )
    stroke_image: ImageRef | None = Field(
        None,
        description="Your stroke: file:NAME.png from the textures folder or upload:HASH.png; "
        "dark is ink; laid along each stroke (left to right along it, top to bottom across "
        "its width), stroke_width texels wide; none: an antialiased line",
    )
    ink_color: Color = Field("#1a1a1f", description="Ink")
    paper_color: Color = Field("#f4efe2", description="Paper")

    @model_validator(mode="after")
    def _check(self) -> HatchingParams:
        if self.length_max < self.length_min:
            raise ValueError("length_max must be at or above length_min")
        return self


PROJECTION_DEFINES: dict[str, tuple[tuple[str, str], ...]] = {
    "dominant": (),
    "blend": (("PROJECTION_BLEND", "1"),),
    "uv": (("PROJECTION_UV", "1"),),
}
STROKE_LOC = ("material", "params", "stroke_image")
DARKEST_LOC = ("material", "params", "darkest")
STAMP_SIZE = (16, 64)  # rows (across) x columns (along) a user's stroke is resampled to


def stroke_stamp(params: HatchingParams, scene: SceneInfo) -> tuple[int, int, bytes] | None:
    """The user's stroke image as the TAM takes it: darkness, 16 x 64, nearest resampled."""
    if params.stroke_image is None:
        return None
    import numpy as np

    from ...render.images import load_user_image

    folders = {"file": scene.textures_dir, "upload": scene.uploads_dir}
    picture = load_user_image(params.stroke_image, folders, loc=STROKE_LOC)
    rows, cols = STAMP_SIZE
    h, w, _ = picture.shape
    r = (np.arange(rows) + 0.5) * h // rows
    c = (np.arange(cols) + 0.5) * w // cols
    ink = 255 - picture[r.astype(int)[:, None], c.astype(int)[None, :]].mean(axis=2)
    return rows, cols, np.round(ink).astype(np.uint8).tobytes()


def tam_spec(params: HatchingParams, stroke: tuple[int, int, bytes] | None = None) -> TamSpec:
    from .hatching_tam import TamSpec

    size = params.tam_size
    levels = int(math.log2(size)) - 4 if size > 64 else 3
    return TamSpec(
        tones=params.tones,
        size=size,
        levels=levels,
        width=params.stroke_width,
        length_min=params.length_min,
        length_max=params.length_max,
        angle=params.angle,
        jitter=params.jitter,
        cross_from=params.cross_from,
        darkest=params.darkest,
        seed=params.seed,
        stroke=stroke,
    )


def _bytes(a: np.ndarray) -> np.ndarray:
    import numpy as np

    return np.clip(np.round(a * 255.0), 0, 255).astype(np.uint8)


def layer_count(tones: int) -> int:
    """Layers of the blend texture: layer j holds tones 3j + 1 .. 3j + 4 in R, G, B, A, so the
    two tones any darkness blends are in one layer (one lookup a pixel)."""
    return (tones - 1) // 3 + 1


@lru_cache(maxsize=8)
def tam_textures(spec: TamSpec) -> tuple[TextureSpec, TextureSpec]:
    """The TAM of ``spec`` (built once per worker, cached by its parameters) as the blend
    texture (a 2D array: tones 1..4 in layer 0, 4..7 in layer 1, 7..8 in layer 2, as RGBA; each
    level its own image) and the threshold texture (R: darkness * 127, 255 where a texel is
    never inked: 2.0 decoded)."""
    import numpy as np

    from .hatching_tam import build_tam

    t = build_tam(spec)
    layers = layer_count(spec.tones)

    def packed() -> list[np.ndarray]:
        out = []
        for ink in t.ink:
            tones, s, _ = ink.shape
            level = np.zeros((layers, s, s, 4), dtype=np.float32)
            for j in range(layers):
                for c in range(4):
                    if 3 * j + c < tones:
                        level[j, :, :, c] = ink[3 * j + c]
            out.append(_bytes(level.reshape(layers * s, s, 4)))
        return out

    def threshold() -> list[np.ndarray]:
        out = []
        for thr in t.threshold:
            out.append(np.where(thr > 1.0, 255, np.round(thr * 127.0)).astype(np.uint8)[:, :, None])
        return out

    blend = packed()
    thresh = threshold()
    for a in (*blend, *thresh):  # cached under the spec, and by digest on the GPU: read-only
        a.setflags(write=False)
    # The threshold image is sampled NEAREST (texel and level): a bilinear threshold between a
    # one-texel stroke and paper crosses the darkness at the stroke's centre and thins it to
    # nothing, and one between two levels' different strokes is neither's (measured: half
    # the ink at a mid tone).
    return (
        TextureSpec(blend[0], "linear", "repeat", levels=tuple(blend[1:]), layers=layers),
        TextureSpec(thresh[0], "nearest", "repeat", levels=tuple(thresh[1:])),
    )


@cache
def _unused(array: bool) -> TextureSpec:
    """Bound for the texture a mode does not read (one whatever the parameters), of the
    sampler's type: a 2D texture array or a 2D texture."""
    import numpy as np

    return TextureSpec(np.zeros((1, 1, 4), dtype=np.uint8), layers=1 if array else None)


def build(params: HatchingParams, scene: SceneInfo) -> MaterialPlan:
    from .hatching_tam import TamUnreachable

    spec = tam_spec(params, stroke_stamp(params, scene))
    try:
        tam, thresh = tam_textures(spec)
    except TamUnreachable as exc:  # the darkest tones out of the strokes' reach
        raise ParameterError(str(exc), DARKEST_LOC) from None
    except ValueError as exc:  # a stroke image too faint to fill the tones
        raise ImageError(str(exc), STROKE_LOC) from None
    blend = params.mode == "blend"
    textures = {
        "u_tam": tam if blend else _unused(array=True),
        "u_threshold": _unused(array=False) if blend else thresh,
    }
    view = ScreenPass(
        TAM_TARGET,
        ProgramSpec("post/fullscreen.vert", "hatching/tam_view.frag"),
        uniforms={
            "u_mode": MODES.index(params.mode),
            "u_tones": params.tones,
            "u_levels": spec.levels,
            "u_ink": rgb(params.ink_color),
            "u_paper": rgb(params.paper_color),
        },
        textures=dict(textures),
    )
    return MaterialPlan(
        program=ProgramSpec(
            "scene/mesh.vert",
            "hatching/hatching.frag",
            defines=PROJECTION_DEFINES[params.projection],
        ),
        uniforms={
            "u_mode": MODES.index(params.mode),
            "u_tones": params.tones,
            "u_bands": params.tone_bands,
            "u_scale": params.scale,
            "u_texels": float(params.tam_size),
            "u_sharpness": params.sharpness,
            "u_ink": rgb(params.ink_color),
            "u_paper": rgb(params.paper_color),
        },
        textures=textures,
        passes=[view],
    )


register(
    Technique(
        name="hatching",
        kind="material",
        title="Hatching (tonal art maps)",
        description=__doc__ or "",
        params=HatchingParams,
        build=build,
        shader_files=("scene/mesh.vert", "hatching/hatching.frag", "hatching/tam_view.frag"),
        targets=(TAM_TARGET,),
    )
)
