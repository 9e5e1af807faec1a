"""X-toon (Barla, Thollot, Markosian 2006): toon shading with a 2D tone map looked up at
(tone, detail) instead of a 1D ramp at n·l.

- tone (the map's x, left to right): ``max(0, n·l)`` of the key light (the first light), per
  fragment or per vertex and interpolated;
- detail D (the map's y, bottom to top), one of
  - orientation: ``D = max(0, n·v)^s`` (the lecture's form): D falls toward silhouettes, giving
    rim light and backlighting;
  - depth: ``D = 1 - log(z / z_min) / log(z_max / z_min)``, clamped to 0..1, with z the view
    depth (distance along the camera axis): the paper's depth-based detail for levels of
    abstraction and aerial perspective; full detail (1) at z_min and nearer, none (0) at z_max
    and beyond, logarithmic between (the paper writes z_max = r z_min with r > 1);
  - highlight: ``D = max(0, r·v)^s``, r = reflect(-l, n): the paper's highlight-based detail,
    near 1 only around the mirror direction of the light.

Tone maps: generated ones by name (rim_light, backlight, highlight, aerial, abstraction; see
``tonemaps.py``) or a user PNG (``file:NAME.png`` from the textures folder, or
``upload:HASH.png``), at most 1024 pixels a side, read like a plot: tone left to right, D bottom
to top. NEAREST keeps the map's bands crisp; LINEAR blends them. The result is multiplied by the
scene's material tint.
"""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator

from ...render.image_refs import ImageRef
from ...render.plan import MaterialPlan, ProgramSpec, TextureSpec
from ...schema_types import Float
from ..base import SceneInfo, Technique
from ..registry import register
from ..schema_rules import active_when, bound, rules
from .tonemaps import tonemap_data

if TYPE_CHECKING:  # imported where data is built, in the worker (techniques/__init__.py)
    import numpy as np

DETAIL_MODES = ("orientation", "depth", "highlight")
ToneMapName = Literal["rim_light", "backlight", "highlight", "aerial", "abstraction", "image"]
IMAGE_LOC = ("material", "params", "image")


class XToonParams(BaseModel):
    model_config = ConfigDict(extra="forbid")

    detail: Literal["orientation", "depth", "highlight"] = Field(
        "orientation",
        description="How the detail D (the tone map's y) is computed: orientation "
        "D = max(0, n·v)^s (rim light, backlight; the lecture's form); depth "
        "D = 1 - log(z/z_min)/log(z_max/z_min) clamped to 0..1, z the view depth (levels of "
        "abstraction, aerial perspective); highlight D = max(0, r·v)^s, r = reflect(-l, n)",
    )
    detail_exponent: Float = Field(
        1.0,
        ge=0.0,
        le=64.0,
        description="s in D = max(0, n·v)^s or max(0, r·v)^s; larger narrows the low-D rim "
        "(orientation) or the high-D spot (highlight); 0 makes D = 1 everywhere",
        json_schema_extra=active_when({"detail": ["orientation", "highlight"]}),
    )
    z_min: Float = Field(
        2.5,
        gt=0.0,
        le=1000.0,
        description="Depth mode: view depth of full detail (D = 1)",
        json_schema_extra=rules(
            active_when({"detail": "depth"}),
            bound("exclusiveMaximum", "z_max", message="less than z_max"),
        ),
    )
    z_max: Float = Field(
        5.0,
        gt=0.0,
        le=10000.0,
        description="Depth mode: view depth of least detail (D = 0); must exceed z_min "
        "(the paper's r = z_max / z_min > 1)",
        json_schema_extra=rules(
            active_when({"detail": "depth"}),
            bound("exclusiveMinimum", "z_min", message="greater than z_min"),
        ),
    )
    tone_map: ToneMapName = Field(
        "rim_light",
        description="Generated tone map by name, or 'image' for the PNG named by 'image'. "
        "x (left to right) is max(0, n·l) of the key light, y (bottom to top) is D",
    )
    image: ImageRef | None = Field(
        None,
        validate_default=True,
        description="tone_map 'image': file:NAME.png from the textures folder or "
        "upload:HASH.png; PNG, 2..1024 pixels a side, converted to RGB; read like a plot "
        "(D = 0 is the bottom row)",
        json_schema_extra=active_when({"tone_map": "image"}),
    )
    filter: Literal["nearest", "linear"] = Field(
        "nearest", description="Tone map filtering: nearest keeps bands crisp, linear blends"
    )
    lighting: Literal["per_vertex", "per_fragment"] = Field(
        "per_fragment",
        description="The tone n·l per fragment, or per vertex and interpolated (the lecture's "
        "cel method); D is always per fragment",
    )

    # Cross-field checks are field validators (on the later field) so that the error's loc
    # names the field to fix.
    @field_validator("z_max")
    @classmethod
    def _z_range(cls, v: float, info: ValidationInfo) -> float:
        z_min = info.data.get("z_min")
        if z_min is not None and v <= z_min:
            raise ValueError(f"z_max must be greater than z_min ({z_min})")
        return v

    @field_validator("image")
    @classmethod
    def _image(cls, v: str | None, info: ValidationInfo) -> str | None:
        if v is None and info.data.get("tone_map") == "image":
            raise ValueError("tone_map 'image' needs an image: file:NAME.png or upload:HASH.png")
        return v


@cache  # one per generated map's name
def _generated(name: str) -> np.ndarray:
    data = tonemap_data(name)
    data.setflags(write=False)
    return data


def tonemap_texture(params: XToonParams, scene: SceneInfo) -> TextureSpec:
    if params.tone_map == "image":
        import numpy as np

        from ...render.images import load_user_image

        assert params.image is not None  # the model validator guarantees it
        folders = {"file": scene.textures_dir, "upload": scene.uploads_dir}
        picture = load_user_image(params.image, folders, loc=IMAGE_LOC)
        # A picture's top row is row 0; the map's D = 0 is its bottom row and GL's t = 0.
        data = np.ascontiguousarray(picture[::-1])
    else:
        data = _generated(params.tone_map)
    return TextureSpec(data, filter=params.filter)


def build(params: XToonParams, scene: SceneInfo) -> MaterialPlan:
    return MaterialPlan(
        program=ProgramSpec("scene/mesh.vert", "xtoon/xtoon.frag"),
        uniforms={
            "u_detail_mode": DETAIL_MODES.index(params.detail),
            "u_detail_exponent": params.detail_exponent,
            "u_z_min": params.z_min,
            "u_z_max": params.z_max,
            "u_per_vertex": params.lighting == "per_vertex",
        },
        textures={"u_tonemap": tonemap_texture(params, scene)},
    )


register(
    Technique(
        name="xtoon",
        kind="material",
        title="X-toon",
        description=__doc__ or "",
        params=XToonParams,
        build=build,
        shader_files=("scene/mesh.vert", "xtoon/xtoon.frag"),
    )
)
