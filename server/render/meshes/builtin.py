"""Built-in meshes: analytic primitives, the Utah teapot and a machined part.

Every mesh is centred at the origin, fits in the unit sphere, is welded (one vertex wherever the
surface is continuous) and winds counter-clockwise seen from outside. Normals are not built
here: the core derives them from the welded topology, so only the topology has to be right.

Conventions: right-handed, +Y up. Surfaces are built as index grids whose rows and columns
follow two parameters (a, b) chosen so that d/da x d/db points outwards; ``grid_faces`` then
gives the right winding and a collapsed row (a pole, a cap centre) just yields index-degenerate
triangles that ``finish`` drops.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .building import check_detail, finish, grid_faces, grid_uv
from .catalog import BUILTIN_NAMES, MAX_DETAIL
from .mesh import MeshData
from .teapot import teapot

# -- helpers -------------------------------------------------------------------------------


def _ring(radius: float | np.ndarray, y: float, phi: np.ndarray, sign: float) -> np.ndarray:
    """Points (r cos phi, y, sign * r sin phi); sign picks which way phi turns around +Y."""
    return np.stack([radius * np.cos(phi), np.full_like(phi, y), sign * radius * np.sin(phi)], -1)


def _wrap(idx: np.ndarray) -> np.ndarray:
    """Append the first column so a grid closes around its periodic parameter."""
    return np.concatenate([idx, idx[:, :1]], axis=1)


# -- primitives ------------------------------------------------------------------------------


def sphere(detail: int = 32) -> MeshData:
    """UV sphere: ``detail`` rings (latitude bands) x ``2*detail`` segments, single-vertex poles.

    Triangles: 2 * segments * (rings - 1). Rows run north to south, columns turn so that
    d/dtheta x d/dphi points out (phi turns clockwise seen from +Y: z = -r sin phi).
    """
    rings, segs = max(check_detail(detail), 2), max(2 * detail, 3)
    theta = np.pi * np.arange(1, rings) / rings
    phi = 2 * np.pi * np.arange(segs) / segs
    body = np.concatenate([_ring(math.sin(t), math.cos(t), phi, -1.0) for t in theta])
    pos = np.concatenate([[[0.0, 1.0, 0.0]], body, [[0.0, -1.0, 0.0]]])
    inner = 1 + np.arange((rings - 1) * segs).reshape(rings - 1, segs)
    idx = _wrap(np.concatenate([np.zeros((1, segs), int), inner, np.full((1, segs), len(pos) - 1)]))
    # UVs: u = phi / pi (0..2 around; the seam is a UV seam only), v = theta / pi (north
    # down): a UV unit is as long both ways at the equator (pi), so strokes keep their shape.
    return finish(pos, grid_faces(idx), "sphere", uv=grid_uv(*idx.shape) * [2.0, 1.0])


def torus(detail: int = 32, minor: float = 0.35) -> MeshData:
    """Torus around +Y: ``2*detail`` major x ``detail`` minor segments, 2 triangles per quad.

    Major radius 1 - minor so the outer equator touches the unit sphere; minor < 0.5 keeps the
    hole open (a self-touching torus would not be a manifold).
    """
    if not 0.0 < minor < 0.5:
        raise ValueError(f"minor radius must be in (0, 0.5), got {minor}")
    n_major, n_minor = max(2 * check_detail(detail), 3), max(detail, 3)
    major = 1.0 - minor
    phi = 2 * np.pi * np.arange(n_major) / n_major
    psi = 2 * np.pi * np.arange(n_minor) / n_minor
    # Rows follow phi (clockwise from +Y), columns psi (outer equator upwards): d/dphi x d/dpsi
    # = (-Z) x (+Y) = +X at (1, 0, 0), i.e. outwards.
    rad = major + minor * np.cos(psi)
    pos = np.stack(
        [
            rad[None, :] * np.cos(phi)[:, None],
            np.broadcast_to(minor * np.sin(psi), (n_major, n_minor)),
            -rad[None, :] * np.sin(phi)[:, None],
        ],
        -1,
    )
    idx = _wrap(np.arange(n_major * n_minor).reshape(n_major, n_minor))
    idx = np.concatenate([idx, idx[:1]], axis=0)  # close the major loop too
    # UVs: u = psi / 2 pi (around the tube, 0..1), v = phi / pi (around the axis, 0..2): a UV
    # unit about as long both ways (2 pi minor = 2.2, pi major = 2.0 at the defaults).
    return finish(pos, grid_faces(idx), "torus", uv=grid_uv(*idx.shape) * [1.0, 2.0])


# (normal, t1, t2) with t1 x t2 = normal, so a face grid over (t1, t2) winds outwards.
_CUBE_FACES = (
    ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
    ((0, 1, 0), (0, 0, 1), (1, 0, 0)),
    ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
    ((0, 0, 1), (1, 0, 0), (0, 1, 0)),
    ((0, 0, -1), (0, 1, 0), (1, 0, 0)),
)


def cube(detail: int = 1) -> MeshData:
    """Cube with half-size 1/sqrt(3) (corners on the unit sphere); detail x detail quads a face."""
    n = check_detail(detail)
    t = np.linspace(-1.0, 1.0, n + 1)
    s = 1.0 / math.sqrt(3.0)
    cell = grid_faces(np.arange((n + 1) ** 2).reshape(n + 1, n + 1))
    pos, faces = [], []
    for k, (normal, t1, t2) in enumerate(_CUBE_FACES):
        grid = (
            np.asarray(normal, float)
            + t[:, None, None] * np.asarray(t1, float)
            + t[None, :, None] * np.asarray(t2, float)
        )
        pos.append(s * grid.reshape(-1, 3))
        faces.append(cell + k * (n + 1) ** 2)
    # The 6 grids duplicate their shared edges and corners; welding merges them.
    return finish(np.concatenate(pos), np.concatenate(faces), "cube")


def cylinder(detail: int = 32) -> MeshData:
    """Capped cylinder around Y, radius = half-height = 1/sqrt(2); ``detail`` segments.

    One vertex grid runs top centre -> top rim -> bottom rim -> bottom centre, so the caps share
    the rim vertices with the side and the fans come out of the collapsed centre rows.
    Triangles: 4 * segments.
    """
    segs = max(check_detail(detail), 3)
    r = h = 1.0 / math.sqrt(2.0)
    phi = 2 * np.pi * np.arange(segs) / segs
    pos = np.concatenate([[[0.0, h, 0.0]], _ring(r, h, phi, -1.0), _ring(r, -h, phi, -1.0)])
    pos = np.concatenate([pos, [[0.0, -h, 0.0]]])
    rims = 1 + np.arange(2 * segs).reshape(2, segs)
    idx = np.concatenate([np.zeros((1, segs), int), rims, np.full((1, segs), len(pos) - 1)])
    return finish(pos, grid_faces(_wrap(idx)), "cylinder")


def tube(detail: int = 32) -> MeshData:
    """Open (uncapped) cylinder around Y, radius = half-height = 1/sqrt(2); ``detail`` segments.

    The cylinder's side without its caps: two rims of ``segments`` border edges each, the
    known answer for border-edge detection. Triangles: 2 * segments.
    """
    segs = max(check_detail(detail), 3)
    r = h = 1.0 / math.sqrt(2.0)
    phi = 2 * np.pi * np.arange(segs) / segs
    pos = np.concatenate([_ring(r, h, phi, -1.0), _ring(r, -h, phi, -1.0)])
    rims = np.arange(2 * segs).reshape(2, segs)
    return finish(pos, grid_faces(_wrap(rims)), "tube")


def mechanical_part(detail: int = 16) -> MeshData:
    """A rectangular steel base plate with a chamfered brass boss and a blind bore on top.

    The whole part is one closed grid: each row is a loop around +Y at the same polar angles
    (the rectangle's loop is the ray projection of those angles, plus its 4 corners so the plate
    edges stay straight), each band between two rows is one face of the profile below. Rows
    share vertices, so the 90° creases (plate edges, boss foot, bore rim and floor) and the
    steel/brass boundary are welded edges. Triangles: 14 * loop size (~ 4*detail + 4).
    """
    n = max(4 * check_detail(detail), 8)
    half_x, half_z = 1.0, 0.65  # plate half-extents
    corner = math.atan2(half_z, half_x)
    phi = np.concatenate(
        [2 * np.pi * np.arange(n) / n, [corner, np.pi - corner, np.pi + corner, -corner]]
    )
    phi = np.unique(np.round(np.mod(phi, 2 * np.pi), 12))  # corners may coincide with samples
    with np.errstate(divide="ignore"):
        rect = np.minimum(half_x / np.abs(np.cos(phi)), half_z / np.abs(np.sin(phi)))

    plate, boss_r, top, chamfer, bore_r, bore_depth = 0.25, 0.42, 0.85, 0.05, 0.2, 0.3
    # Profile (radius, height, material of the band that *ends* at this row). With phi turning
    # counter-clockwise from +Y (z = +r sin phi), d/drow x d/dphi points outwards when the
    # profile goes out along the bottom, up the sides and inwards over the tops, down the bore.
    profile: list[tuple[float | np.ndarray, float, int]] = [
        (0.0, 0.0, 0),  # bottom centre
        (rect, 0.0, 0),  # bottom face (fan)
        (rect, plate, 0),  # plate sides
        (boss_r, plate, 0),  # plate top, ring around the boss
        (boss_r, top - chamfer, 1),  # boss side
        (boss_r - chamfer, top, 1),  # 45° chamfer
        (bore_r, top, 1),  # boss top annulus
        (bore_r, top - bore_depth, 1),  # bore wall
        (0.0, top - bore_depth, 1),  # bore floor (fan)
    ]
    loops = [_ring(np.broadcast_to(r, phi.shape), y, phi, 1.0) for r, y, _ in profile]
    idx = _wrap(np.arange(len(profile) * len(phi)).reshape(len(profile), len(phi)))
    bands = [grid_faces(idx[k : k + 2]) for k in range(len(profile) - 1)]
    material = np.repeat([m for _, _, m in profile[1:]], [len(b) for b in bands])
    # The centre rows are len(phi) copies of one point: welding collapses them to one vertex.
    return finish(
        np.concatenate(loops),
        np.concatenate(bands),
        "part",
        material,
        ("steel", "brass"),
    )


# -- registry --------------------------------------------------------------------------------


def _teapot(detail: int | None) -> MeshData:
    return teapot() if detail is None else teapot(detail)


def _optional(fn: Callable[..., MeshData]) -> Callable[[int | None], MeshData]:
    return lambda detail: fn() if detail is None else fn(detail)


BUILTIN_MESHES: dict[str, Callable[[int | None], MeshData]] = {
    "sphere": _optional(sphere),
    "torus": _optional(torus),
    "cube": _optional(cube),
    "cylinder": _optional(cylinder),
    "teapot": _teapot,
    "part": _optional(mechanical_part),
    "tube": _optional(tube),
}
assert tuple(BUILTIN_MESHES) == BUILTIN_NAMES


def load_builtin(name: str, detail: int | None) -> MeshData:
    """Build a built-in mesh; ``None`` detail means the mesh's own default."""
    if name not in BUILTIN_MESHES:
        raise KeyError(f"unknown built-in mesh {name!r}; known: {', '.join(BUILTIN_MESHES)}")
    if detail is not None:
        check_detail(detail)
        cap = MAX_DETAIL.get(name)
        if cap is not None and detail > cap:
            # Beyond it the render misses the deadline (the teapot grows as 64·d² triangles).
            raise ValueError(f"detail of builtin:{name} must be at most {cap}")
    return BUILTIN_MESHES[name](detail)
