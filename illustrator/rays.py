"""Ray queries on a Scene's trimmed patches and metaballs: the kernel's RayScene, built
once per scene.

Python decides what to hand over (the flattened patches, maps, trims and tolerances, the
balls); the kernel clips every ray against the patches and balls its BVHs select, on all
cores. A metaball hit has face METABALLS, no patch and no (u, v).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from . import _kernel
from .scene import MapKind, Metaballs, Scene

# Hits within this fraction of the scene's diagonal of a trim loop count as on the face
# when the source states no tolerance of its own: well above the rounding of trims that
# meet at shared edges, far below anything a drawing or a plate can show.
RELATIVE_TRIM_TOLERANCE = 1e-9

# A loop lies on its face's parameter box if its segments do within this fraction of
# the box size; such a face needs no trimming test.
BOX_LOOP_TOLERANCE = 1e-12

# Gaps between a loop's consecutive trims up to this fraction of the loop's extent are
# rounding, closed by moving a segment's start (a drawing cannot show the bend); wider
# ones are bridged by a line.
LOOP_GAP_MOVED = 1e-9

_MAP_CODES = {MapKind.LINEAR: 0, MapKind.HALF_ANGLE: 1, MapKind.LOGARITHMIC: 2}
_QUADRIC_CODES = {"plane": 1, "cylinder": 2, "cone": 3, "sphere": 4, "torus": 5}  # kernel's QuadricKind

# The `face` of a hit on the metaballs' iso-surface (faces count from 0, a miss is -1).
METABALLS = _kernel.METABALL_FACE


@dataclass(frozen=True)
class Hits:
    """Per ray: `t` (inf for a miss), `face` and `patch` (-1 for a miss; a metaball hit
    has face METABALLS and patch -1), the face parameters `u`, `v` (NaN on metaballs),
    the unit outward `normal`, the clipping `iterations` the ray took (all patches and
    ball sections it was tested against), and the `body` hit (-1 for a miss)."""

    t: np.ndarray
    face: np.ndarray
    patch: np.ndarray
    u: np.ndarray
    v: np.ndarray
    normal: np.ndarray
    iterations: np.ndarray
    bodies: np.ndarray = field(repr=False)  # the body of each face (body_table)

    @cached_property
    def body(self) -> np.ndarray:
        # Gathered when first asked for: most callers (plates, visibility) never do, and
        # for a million rays it was 2 ms of a sphere's 37.
        return self.bodies[self.face]

    @property
    def hit(self) -> np.ndarray:
        return np.isfinite(self.t)

    def __len__(self) -> int:
        return len(self.t)


def _parameter_box(face) -> tuple[float, float, float, float]:
    u0 = min(min(p.u_map.lo, p.u_map.hi) for p in face.patches)
    u1 = max(max(p.u_map.lo, p.u_map.hi) for p in face.patches)
    v0 = min(min(p.v_map.lo, p.v_map.hi) for p in face.patches)
    v1 = max(max(p.v_map.lo, p.v_map.hi) for p in face.patches)
    return u0, u1, v0, v1


def needs_trimming(face) -> bool:
    """False when the face is its patches' whole parameter box: no loops, or a single
    loop of straight segments running along the box's sides (a Bezier patch file, a
    plane or cylinder cut square)."""
    if not face.loops:
        return False
    if len(face.loops) > 1:
        return True
    segments = face.loops[0].segments
    if not segments:
        return False
    if any(seg.degree != 1 for seg in segments):
        return True
    u0, u1, v0, v1 = _parameter_box(face)
    tol_u, tol_v = BOX_LOOP_TOLERANCE * (u1 - u0), BOX_LOOP_TOLERANCE * (v1 - v0)
    nets = np.stack([seg.control_points for seg in segments])  # (k, 2, 3): both ends of each
    u, v = (nets[..., :2] / nets[..., 2:]).transpose(2, 0, 1)
    along_u = np.all(np.abs(v - v0) <= tol_v, axis=1) | np.all(np.abs(v - v1) <= tol_v, axis=1)
    along_v = np.all(np.abs(u - u0) <= tol_u, axis=1) | np.all(np.abs(u - u1) <= tol_u, axis=1)
    return not bool(np.all(along_u | along_v))


def closed_loop(segments) -> tuple[np.ndarray, np.ndarray]:
    """The loop's control points, stacked, with each segment starting exactly where the
    one before ends, and the number of control points of each segment. Source trims meet
    only within their tolerance; a gap, however small, would let the winding count of a
    test line through it come out wrong far from the boundary. A gap of rounding size is
    closed by moving the segment's start; a wider one by a line segment across it, which
    leaves both trims as they are (moving a start 1.6e-3 bent Gemini's hole edge over a
    hit 1.3e-3 inside the face)."""
    sizes = np.array([len(seg.control_points) for seg in segments], dtype=np.int64)
    if not len(sizes):
        return np.zeros((0, 3)), sizes
    points = np.concatenate([seg.control_points for seg in segments], dtype=np.float64)
    last = np.cumsum(sizes) - 1
    first, before = last - sizes + 1, np.roll(last, 1)
    end, start = points[before, :2] / points[before, 2:], points[first, :2] / points[first, 2:]
    extent = float(np.max(np.ptp(np.concatenate([end, start]), axis=0)))
    wide = np.max(np.abs(start - end), axis=1) > LOOP_GAP_MOVED * extent
    # A segment has two control points or more: no end read here is a start written.
    points[first[~wide], :2] = end[~wide] * points[first[~wide], 2:]
    if wide.any():
        bridges = np.stack([np.c_[end[wide], np.ones(wide.sum())], np.c_[start[wide], np.ones(wide.sum())]], axis=1)
        points = np.insert(points, np.repeat(first[wide], 2), bridges.reshape(-1, 3), axis=0)
        sizes = np.insert(sizes, np.flatnonzero(wide), 2)
    return points, sizes


def build_metaball_field(balls: Metaballs) -> _kernel.MetaballField:
    """The kernel's field of the balls (it checks them: finite centres, positive radii,
    a positive threshold)."""
    return _kernel.make_metaball_field(
        np.ascontiguousarray(balls.centers, dtype=np.float64),
        np.ascontiguousarray(balls.radii, dtype=np.float64),
        np.ascontiguousarray(balls.densities, dtype=np.float64), float(balls.threshold))


def quadric_arrays(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Per face, the kernel's surface kind (0: none, clip the patches) and its 15 numbers:
    frame O, X, Y, Z, radius, semi-angle, minor radius (Quadric)."""
    kinds = np.zeros(len(scene.faces), dtype=np.int32)
    frames = np.zeros((len(scene.faces), 15))
    for i, face in enumerate(scene.faces):
        q = face.quadric
        if q is not None:
            kinds[i] = _QUADRIC_CODES[q.kind]
            frames[i, :12] = q.frame.reshape(-1)
            frames[i, 12:] = q.radius, q.semi_angle, q.minor_radius
    return kinds, frames


def build_ray_scene(scene: Scene) -> _kernel.RayScene:
    """Flatten the scene's patches, trims and metaballs into the kernel's RayScene."""
    patches = [(f_index, p) for f_index, f in enumerate(scene.faces) for p in f.patches]
    balls = scene.metaballs if scene.metaballs is not None and len(scene.metaballs.radii) else None
    if not patches and balls is None:
        raise _kernel.InvalidInputError("the scene has no patches or metaballs to intersect")
    too_high = [p.degree for _, p in patches if max(p.degree) > _kernel.MAX_PATCH_DEGREE]
    if too_high:
        raise _kernel.DegreeTooHighError(
            f"a patch of degree {too_high[0]} is above the kernel's limit of "
            f"{_kernel.MAX_PATCH_DEGREE}")
    nets = [p.control_points.reshape(-1, 4) for _, p in patches]
    points = np.concatenate(nets) if nets else np.zeros((0, 4))
    sizes = np.array([(p.degree[0] + 1) * (p.degree[1] + 1) for _, p in patches], dtype=np.int64)
    first = (np.cumsum(sizes) - sizes).astype(np.int32)
    maps = lambda m: (m.lo, m.hi, _MAP_CODES[m.kind])  # noqa: E731
    floor = RELATIVE_TRIM_TOLERANCE * max(scene.diagonal(), np.finfo(float).tiny)

    trim_points, seg_sizes, loop_first, face_first = [], [], [0], [0]
    segments = 0
    for face in scene.faces:
        if needs_trimming(face):
            for loop in face.loops:
                loop_points, sizes = closed_loop(loop.segments)
                trim_points.append(loop_points)
                seg_sizes.append(sizes)
                segments += len(sizes)
                loop_first.append(segments)
        face_first.append(len(loop_first) - 1)
    trims = np.concatenate(trim_points) if trim_points else np.zeros((0, 3))
    seg_size = np.concatenate(seg_sizes) if seg_sizes else np.zeros(0, dtype=np.int64)
    seg_first, seg_degree = np.cumsum(seg_size) - seg_size, seg_size - 1

    kinds, frames = quadric_arrays(scene)
    i32 = lambda values: np.ascontiguousarray(values, dtype=np.int32)  # noqa: E731
    f64 = lambda values: np.ascontiguousarray(values, dtype=np.float64).reshape(-1, 3)  # noqa: E731
    rs = _kernel.make_ray_scene(
        np.ascontiguousarray(points, dtype=np.float64), first,
        i32([p.degree[0] for _, p in patches]), i32([p.degree[1] for _, p in patches]),
        i32([f for f, _ in patches]),
        f64([maps(p.u_map) for _, p in patches]), f64([maps(p.v_map) for _, p in patches]),
        np.ascontiguousarray([f.reversed for f in scene.faces], dtype=np.uint8),
        np.ascontiguousarray([max(f.tolerance, floor) for f in scene.faces], dtype=np.float64),
        i32([f.body for f in scene.faces]), np.ascontiguousarray(trims, dtype=np.float64), i32(seg_first), i32(seg_degree),
        i32(loop_first), i32(face_first), kinds, frames)
    if balls is not None:
        rs.set_metaballs(build_metaball_field(balls))
    return rs


def ray_scene(scene: Scene) -> _kernel.RayScene:
    """The scene's RayScene, built on first use and kept on the scene."""
    if scene._ray_scene is None:
        scene._ray_scene = build_ray_scene(scene)
    return scene._ray_scene


def _rays(values, name: str) -> np.ndarray:
    a = np.asarray(values, dtype=np.float64)
    if a.ndim == 1 and a.shape == (3,):
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise _kernel.InvalidInputError(f"{name} must have shape (n, 3), got {np.shape(values)}")
    return np.ascontiguousarray(a)


def _ray_batch(origins, directions, t_min, t_max):
    """Contiguous (o, d, t_min, t_max) arrays for n rays, of the shapes the kernel takes.
    The kernel checks each ray's values as it reads them (finite, a direction other
    than zero, no NaN in the range) and names the first bad ray."""
    o = _rays(origins, "origins")
    d = _rays(directions, "directions")
    if len(o) != len(d):
        raise _kernel.InvalidInputError(f"{len(o)} origins but {len(d)} directions")
    return o, d, _ray_range(t_min, len(o)), _ray_range(t_max, len(o))


def _ray_range(values, n: int) -> np.ndarray:
    """One end of the rays' t ranges: (n,), or (1,) where all rays share it (the kernel
    reads it for every ray, and a million rays need no copies of one number)."""
    a = np.asarray(values, dtype=np.float64)
    if a.size == 1:
        return a.reshape(1).copy()
    return np.ascontiguousarray(np.broadcast_to(a, (n,)))


def body_table(scene: Scene) -> np.ndarray:
    """The body index of each face, indexed by a hit's face: the metaballs' body at
    METABALLS, -1 at -1 (a miss). Built on first use and kept on the scene, as its
    RayScene is: not a loop over the faces on every query."""
    if scene._body_table is None:
        table = np.array([f.body for f in scene.faces] + [-1, -1], dtype=np.int32)
        if scene.metaballs is not None:
            table[METABALLS] = scene.metaballs.body  # the second last entry: face -2
        table.flags.writeable = False  # shared by every Hits of the scene
        scene._body_table = table
    return scene._body_table


def intersect(scene: Scene, origins, directions, t_min=0.0, t_max=np.inf,
              any_hit: bool = False) -> Hits:
    """Nearest hits of the rays o + t d, t_min < t < t_max (t in units of |d|); with
    `any_hit`, whichever hit is found first (enough for shadow rays)."""
    o, d, lo, hi = _ray_batch(origins, directions, t_min, t_max)
    t, face, patch, u, v, normal, iterations = ray_scene(scene).intersect(o, d, lo, hi, bool(any_hit))
    return Hits(t, face, patch, u, v, normal, iterations, body_table(scene))


@dataclass(frozen=True)
class AllHits:
    """Every hit of every ray: hits of ray i are rows offsets[i]:offsets[i + 1] of the
    arrays, in increasing t (faces, patches, u, v, normals and bodies as in `Hits`).
    `iterations` is per ray."""

    offsets: np.ndarray
    t: np.ndarray
    face: np.ndarray
    patch: np.ndarray
    u: np.ndarray
    v: np.ndarray
    normal: np.ndarray
    iterations: np.ndarray
    body: np.ndarray

    def counts(self) -> np.ndarray:
        return np.diff(self.offsets)

    def of_ray(self, i: int) -> slice:
        return slice(int(self.offsets[i]), int(self.offsets[i + 1]))


def intersect_all(scene: Scene, origins, directions, t_min=0.0, t_max=np.inf) -> AllHits:
    """All hits of the rays o + t d with t_min < t < t_max. Where a ray meets an edge
    shared by two faces, both faces' hits are listed; every crossing of the metaballs'
    surface (entering and leaving) is a hit."""
    o, d, lo, hi = _ray_batch(origins, directions, t_min, t_max)
    offsets, t, face, patch, u, v, normal, iterations = ray_scene(scene).intersect_all(o, d, lo, hi)
    return AllHits(offsets, t, face, patch, u, v, normal, iterations, body_table(scene)[face])
