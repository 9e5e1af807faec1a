"""The preset model (pydantic v2): a scene, a material technique, edge and post passes.

The technique entries are discriminated unions built from the registry, so the preset's JSON
Schema shows every technique's parameters and an unknown technique is a 422 listing the known.
"""

from __future__ import annotations

import re
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PlainValidator,
    ValidationInfo,
    WithJsonSchema,
    create_model,
    field_validator,
    model_validator,
)

from .render.meshes.catalog import MAX_DETAIL
from .render.shader_source import MAX_SOURCE_BYTES, SHADER_PATH_RE, check_shader_path
from .schema_types import Color, Direction, Float, Int, Vec3, is_finite_number, json_integer
from .techniques import by_kind
from .techniques.base import TechniqueKind

# Every pattern is used with fullmatch ('$' alone also matches before a final newline).
UNIFORM_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,63}$")
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_\-]{0,63}$")
MAX_LIGHTS = 4
DEFAULT_MATERIAL = "cel"
MAX_SIZE = 4096  # hard ceiling; the server's TOONLAB_MAX_SIZE may be lower
# A file name stays far below the 255 bytes a file system allows (a longer one is refused by
# the OS with "file name too long" where it is opened, which is no message for a user).
MESH_SOURCE_RE = re.compile(
    r"^(builtin:[a-z]{1,32}|file:[A-Za-z0-9_\-][A-Za-z0-9_\-.]{0,127}"
    r"|upload:[0-9a-f]{16,64}\.[a-z]{1,8})$"
)
MAX_UNIFORM_VALUES = 16


def _uniform_value(value: Any) -> float | bool | list[float]:
    """A bool (for a GLSL bool; the renderer checks the declaration), a number, or a list of
    1..16 numbers (a vecN or an array). One error for the whole value, not one per union arm."""
    if isinstance(value, bool):
        return value
    values = value if isinstance(value, list) else [value]
    if not 1 <= len(values) <= MAX_UNIFORM_VALUES or not all(map(is_finite_number, values)):
        raise ValueError(
            f"a custom uniform is true/false, a finite number or a list of 1-{MAX_UNIFORM_VALUES} "
            "finite numbers"
        )
    return [float(x) for x in values] if isinstance(value, list) else float(value)


UniformValue = Annotated[
    float | bool | list[float],
    PlainValidator(_uniform_value),
    WithJsonSchema(
        {
            "anyOf": [
                {"type": "number"},
                {"type": "boolean"},
                {
                    "type": "array",
                    "items": {"type": "number"},
                    "minItems": 1,
                    "maxItems": MAX_UNIFORM_VALUES,
                },
            ]
        }
    ),
]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class MeshSpec(Strict):
    source: str = Field(
        "builtin:teapot",
        description="builtin:NAME (sphere, torus, cube, cylinder, teapot, part), file:NAME from "
        "the meshes folder, or upload:HASH.EXT as returned by POST /api/meshes",
    )
    detail: Int | None = Field(
        None,
        ge=1,
        le=max(MAX_DETAIL.values()),
        description="Tessellation of a built-in, at most: "
        + ", ".join(f"{k} {v}" for k, v in MAX_DETAIL.items())
        + " (what renders within the default deadline at 2048² on llvmpipe, with a 2x margin)",
    )
    normals: Literal["smooth", "flat", "auto"] = Field(
        "smooth", description="smooth (welded, averaged), flat (per face), auto (split at creases)"
    )
    crease_angle: Float = Field(
        30.0, gt=0.0, lt=180.0, description="auto normals: split where face normals differ more"
    )
    rotation: Vec3 = Field((0.0, 0.0, 0.0), description="Euler angles X, Y, Z in degrees")
    up: Literal["y", "z"] = Field(
        "y",
        description="The model's up axis: y (glTF, most OBJ) or z (many scans and CAD exports), "
        "turned upright to +Y before the rotation",
    )

    @field_validator("source")
    @classmethod
    def _source(cls, v: str) -> str:
        if not MESH_SOURCE_RE.fullmatch(v) or ".." in v:
            raise ValueError(
                "mesh source must be builtin:NAME, file:NAME.EXT (at most 128 letters, digits, "
                "'_', '-' or '.') or upload:HASH.EXT"
            )
        return v

    @field_validator("detail")
    @classmethod
    def _detail_within_the_builtin_maximum(cls, v: int | None, info: ValidationInfo) -> int | None:
        kind, _, name = str(info.data.get("source", "")).partition(":")
        cap = MAX_DETAIL.get(name) if kind == "builtin" else None
        if cap is not None and v is not None and v > cap:
            raise ValueError(f"detail of builtin:{name} must be at most {cap}, got {v}")
        return v


class CameraBase(Strict):
    """What both camera types share: where it is, where it looks, its clip planes."""

    eye: Vec3 = Field((0.0, 0.8, 3.6), description="Camera position, world space")
    target: Vec3 = Field((0.0, 0.0, 0.0), description="The point looked at")
    up: Direction = Field((0.0, 1.0, 0.0), description="Up direction (not along the view)")
    near: Float = Field(0.05, gt=0.0, description="Near clip distance")
    far: Float = Field(50.0, gt=0.0, description="Far clip distance")

    @model_validator(mode="after")
    def _check(self) -> CameraBase:
        forward = [t - e for t, e in zip(self.target, self.eye, strict=True)]
        if sum(c * c for c in forward) < 1e-12:
            raise ValueError("eye and target must differ")
        up = self.up
        cross = (
            forward[1] * up[2] - forward[2] * up[1],
            forward[2] * up[0] - forward[0] * up[2],
            forward[0] * up[1] - forward[1] * up[0],
        )
        if sum(c * c for c in cross) < 1e-12:
            raise ValueError("up must not be parallel to the view direction")
        if self.far <= self.near:
            raise ValueError("far must be greater than near")
        return self


class PerspectiveCamera(CameraBase):
    type: Literal["perspective"] = "perspective"
    fov: Float = Field(40.0, gt=1.0, lt=170.0, description="Vertical field of view, degrees")


class OrthographicCamera(CameraBase):
    type: Literal["orthographic"] = "orthographic"
    eye: Vec3 = Field((0.0, 0.0, 5.0), description="Camera position, world space")
    height: Float = Field(2.2, gt=0.0, description="Height of the view volume in world units")


Camera = Annotated[PerspectiveCamera | OrthographicCamera, Field(discriminator="type")]


class Light(Strict):
    direction: Direction = Field(
        (0.4, 0.7, 0.6), description="World-space direction from the surface toward the light (l)"
    )
    color: Color = "#ffffff"
    intensity: Float = Field(
        1.0,
        ge=0.0,
        le=1000.0,
        description="Multiplies the colour (u_light_color): above 1 the lit colours pass 1, "
        "which an 8-bit scene target clips and an HDR one (the preset's hdr) keeps",
    )


class Scene(Strict):
    mesh: MeshSpec = MeshSpec()
    camera: Camera = PerspectiveCamera()
    lights: list[Light] = Field(default_factory=lambda: [Light()], max_length=MAX_LIGHTS)
    background: Color = "#2b2f3a"
    material_tints: list[Color] = Field(
        default_factory=list,
        max_length=8,
        description="Colour multiplier per material id (OBJ usemtl groups); white when absent",
    )

    @field_validator("mesh", mode="before")
    @classmethod
    def _mesh_shorthand(cls, v: Any) -> Any:
        return {"source": v} if isinstance(v, str) else v


class _NoTechniqueEntry(Strict):
    technique: str
    params: dict[str, Any] = Field(default_factory=dict)


def _no_technique(kind: str) -> Any:
    """Entries of a kind that has no technique yet: always rejected, saying so."""

    def reject(value: Any) -> Any:
        raise ValueError(f"no {kind} techniques exist yet; this list must be empty")

    return Annotated[_NoTechniqueEntry, AfterValidator(reject)]


def _known_technique(kind: TechniqueKind) -> Any:
    """Reject an unknown technique name with the list of known ones, before the union does."""

    def check(value: Any) -> Any:
        names = [t.name for t in by_kind(kind)]
        if isinstance(value, dict) and value.get("technique") not in names:
            raise ValueError(
                f"unknown {kind} technique {value.get('technique')!r}; known: {', '.join(names)}"
            )
        return value

    return BeforeValidator(check)


def _entry_type(kind: TechniqueKind) -> Any:
    techs = by_kind(kind)
    if not techs:
        return _no_technique(kind)
    models = [
        create_model(
            f"{t.name.title().replace('_', '')}{kind.title()}",
            __base__=Strict,
            technique=(Literal[t.name], Field(description=t.title)),  # type: ignore[valid-type]
            params=(t.params, Field(default_factory=t.params)),
        )
        for t in techs
    ]
    if len(models) == 1:
        return Annotated[models[0], _known_technique(kind)]
    union = models[0]
    for m in models[1:]:
        union = union | m  # type: ignore[assignment]
    return Annotated[union, Field(discriminator="technique"), _known_technique(kind)]


MaterialEntry = _entry_type("material")
EdgeEntry = _entry_type("edge")
PostEntry = _entry_type("post")


class Preset(Strict):
    # Each documented rule is also in the JSON Schema (json_schema_extra), so the schema tells a
    # client what is accepted; the validators below keep their own, clearer messages.
    name: str = Field(
        "untitled",
        description="Letters, digits, '_' and '-'; the file name",
        json_schema_extra={"pattern": NAME_RE.pattern, "maxLength": 64},
    )
    description: str = Field("", max_length=2000)
    size: tuple[Int, Int] = Field(
        (512, 512),
        description=f"Output [width, height] in pixels, each 16..{MAX_SIZE}",
        json_schema_extra={
            "prefixItems": [{"type": "integer", "minimum": 16, "maximum": MAX_SIZE}] * 2
        },
    )
    samples: Annotated[Literal[1, 2, 4, 8], BeforeValidator(json_integer)] = Field(
        1, description="MSAA samples (capped at the GL limit)"
    )
    hdr: Literal["off", "rgba16f", "rgba32f"] = Field(
        "off",
        description="The scene target's format: off (RGBA8, clipped at 1) or a float target "
        "(RGBA16F, RGBA32F) keeping values above 1 for tone mapping and bloom",
    )
    scene: Scene = Scene()
    material: MaterialEntry = Field(  # type: ignore[valid-type]
        default_factory=lambda: {"technique": DEFAULT_MATERIAL}, validate_default=True
    )
    edges: list[EdgeEntry] = Field(default_factory=list, max_length=8)  # type: ignore[valid-type]
    post: list[PostEntry] = Field(default_factory=list, max_length=16)  # type: ignore[valid-type]
    shaders: dict[str, str] = Field(
        default_factory=dict,
        description="GLSL overrides: new source for any shader file, by its path under shaders/",
        json_schema_extra={
            "propertyNames": {"pattern": SHADER_PATH_RE.pattern},
            "maxProperties": 32,
        },
    )
    stages: dict[str, str] = Field(
        default_factory=dict,
        description="Stage replacements: a technique's stage file (the key, e.g. "
        "'cel/cel.frag') is built from another file (the value, e.g. 'my/bands.frag': on disk "
        "or in `shaders`) in every program that uses it; the suffix must match",
    )

    uniforms: dict[str, UniformValue] = Field(
        default_factory=dict,
        description="Values for uniforms declared in edited GLSL that no technique sets "
        "(the page makes controls from '// @range' annotations); set on every program that "
        "declares one, where its pass does not set it",
        json_schema_extra={"propertyNames": {"pattern": UNIFORM_RE.pattern}, "maxProperties": 64},
    )

    @field_validator("uniforms")
    @classmethod
    def _uniforms(cls, v: dict[str, float | bool | list[float]]) -> dict:
        if len(v) > 64:
            raise ValueError("at most 64 custom uniforms")
        for name in v:
            if not UNIFORM_RE.fullmatch(name):
                raise ValueError(f"{name!r} is not a GLSL identifier")
        return v

    @field_validator("name")
    @classmethod
    def _name(cls, v: str) -> str:
        if not NAME_RE.fullmatch(v):
            raise ValueError(
                "a preset name is 1-64 letters, digits, '_' or '-', not starting with '_' or '-'"
            )
        return v

    @field_validator("size")
    @classmethod
    def _size(cls, v: tuple[int, int]) -> tuple[int, int]:
        if not all(16 <= s <= MAX_SIZE for s in v):
            raise ValueError(f"width and height must be within 16..{MAX_SIZE}")
        return v

    @field_validator("shaders")
    @classmethod
    def _shaders(cls, v: dict[str, str]) -> dict[str, str]:
        if len(v) > 32:
            raise ValueError("at most 32 shader overrides")
        for path, source in v.items():
            check_shader_path(path)
            if len(source.encode()) > MAX_SOURCE_BYTES:
                raise ValueError(f"override {path!r} is larger than {MAX_SOURCE_BYTES} bytes")
        return v

    @field_validator("stages")
    @classmethod
    def _stages(cls, v: dict[str, str]) -> dict[str, str]:
        if len(v) > 16:
            raise ValueError("at most 16 stage replacements")
        for stage, path in v.items():
            check_shader_path(stage)
            check_shader_path(path)
            if stage.rsplit(".", 1)[1] != path.rsplit(".", 1)[1] or stage.endswith(".glsl"):
                raise ValueError(
                    f"stage {stage!r} can only be replaced by a file of the same stage "
                    f"(.vert, .geom or .frag), not {path!r}"
                )
        return v

    @property
    def width(self) -> int:
        return self.size[0]

    @property
    def height(self) -> int:
        return self.size[1]


# Tagged unions put the chosen member's tag into an error's location: by the key holding the
# union (or the list of them), the tags that may follow it.
UNION_TAGS: dict[str, frozenset[str]] = {
    "material": frozenset(t.name for t in by_kind("material")),
    "edges": frozenset(t.name for t in by_kind("edge")),
    "post": frozenset(t.name for t in by_kind("post")),
    "camera": frozenset(
        m.model_fields["type"].default for m in (PerspectiveCamera, OrthographicCamera)
    ),
}
LIST_UNIONS = ("edges", "post")


def json_path(loc: tuple | list) -> list:
    """A pydantic error location as the JSON path the user wrote.

    Discriminated unions add the member's tag to the location ('material', 'cel', 'params',
    ...; 'scene', 'camera', 'perspective', 'up'); the preset has no such key, so it is dropped.
    """
    out: list = []
    for item in loc:
        holder = None
        if out and isinstance(out[-1], str) and out[-1] not in LIST_UNIONS:
            holder = out[-1]
        elif len(out) >= 2 and isinstance(out[-1], int) and out[-2] in LIST_UNIONS:
            holder = out[-2]
        if isinstance(item, str) and item in UNION_TAGS.get(holder or "", ()):
            continue
        out.append(item)
    return out


# Pydantic's words before a validator's own message ("Value error, width and height must
# be ..."), also where one message carries another's (a nested model's first error).
LIBRARY_PREFIX_RE = re.compile(r"\b(?:Value error|Assertion failed), ")


def plain_message(msg: str) -> str:
    """A validation message as the validator wrote it, without pydantic's prefixes."""
    return LIBRARY_PREFIX_RE.sub("", msg)


def clean_errors(errors: list[dict]) -> list[dict]:
    """Pydantic errors for an answer: JSON paths, no echoed input, no doc links, no library
    prefixes in the messages."""
    return [
        {
            **{k: v for k, v in e.items() if k not in ("input", "url", "ctx")},
            "loc": json_path(e["loc"]),
            **({"msg": plain_message(e["msg"])} if isinstance(e.get("msg"), str) else {}),
        }
        for e in errors
    ]


def error_summary(errors: list[dict[str, Any]], whole: str = "request") -> str:
    """One line for a list of validation errors: the first (where, what), and how many more;
    ``whole`` names the place of an error with no location."""
    if not errors:
        return f"the {whole} is invalid"
    first = errors[0]
    where = ".".join(str(p) for p in first.get("loc") or ()) or whole
    text = f"{where}: {plain_message(str(first.get('msg') or first.get('message') or 'invalid'))}"
    return text + (f" (and {len(errors) - 1} more)" if len(errors) > 1 else "")
