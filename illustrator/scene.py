"""The model the engines see: faces as trimmed rational Bezier patches, model edges as
rational Bezier segments, metaballs, and views. Plain dataclasses over numpy arrays.

Parameter maps. A patch covers a rectangle of its face's parameter space, and a curve
segment an interval of its curve's parameter. Along a B-spline knot span, or a line, the
piece's own parameter s in [0, 1] runs linearly over that interval. Along a circle the
face parameter is an angle, which no rational parametrisation follows linearly; the
exact rational quadratic arc over [a, b] (b - a <= pi/2) instead satisfies
    tan((theta - m) / 2) = tan(h / 2) (2 s - 1),   m = (a + b) / 2,  h = (b - a) / 2,
the stereographic parametrisation of the circle. A hyperbola O + a cosh(t) X + b sinh(t) Y
is rational in u = e^t (weight u), so its exact pieces run linearly in e^t:
    t = log(e^a + (e^b - e^a) s).
`ParameterMap` holds which of the three applies, so trim curves stay exactly in the
face's own parameter space.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from .materials import Material
from .stage import Stage


class MapKind(enum.Enum):
    LINEAR = "linear"
    HALF_ANGLE = "half_angle"
    LOGARITHMIC = "logarithmic"


@dataclass(frozen=True)
class ParameterMap:
    """How a piece's parameter s in [0, 1] maps onto its owner's interval [lo, hi]."""

    lo: float
    hi: float
    kind: MapKind = MapKind.LINEAR

    def to_owner(self, s):
        """Owner parameter (face u or v, curve t) of piece parameter s."""
        s = np.asarray(s, dtype=np.float64)
        if self.kind is MapKind.LINEAR:
            return self.lo + (self.hi - self.lo) * s
        if self.kind is MapKind.LOGARITHMIC:
            a, b = math.exp(self.lo), math.exp(self.hi)
            return np.log(a + (b - a) * s)
        m, h = 0.5 * (self.lo + self.hi), 0.5 * (self.hi - self.lo)
        return m + 2.0 * np.arctan(math.tan(0.5 * h) * (2.0 * s - 1.0))

    def to_piece(self, x):
        """Piece parameter s of owner parameter x (the inverse of to_owner)."""
        x = np.asarray(x, dtype=np.float64)
        if self.kind is MapKind.LINEAR:
            return (x - self.lo) / (self.hi - self.lo)
        if self.kind is MapKind.LOGARITHMIC:
            a, b = math.exp(self.lo), math.exp(self.hi)
            return (np.exp(x) - a) / (b - a)
        m, h = 0.5 * (self.lo + self.hi), 0.5 * (self.hi - self.lo)
        return 0.5 * (np.tan(0.5 * (x - m)) / math.tan(0.5 * h) + 1.0)


@dataclass
class Patch:
    """Rational tensor-product Bezier patch: control points (m+1, n+1, 4) homogeneous
    (w x, w y, w z, w) on [0, 1]^2, covering u_map x v_map of its face's parameters."""

    control_points: np.ndarray
    u_map: ParameterMap
    v_map: ParameterMap

    @property
    def degree(self) -> tuple[int, int]:
        return self.control_points.shape[0] - 1, self.control_points.shape[1] - 1


@dataclass
class CurveSegment:
    """Rational Bezier segment: control points (k, d + 1) homogeneous (w x, ..., w) on
    [0, 1], covering `map` of its curve's parameter (d = 2 for trims, 3 for edges)."""

    control_points: np.ndarray
    map: ParameterMap

    @property
    def degree(self) -> int:
        return self.control_points.shape[0] - 1


@dataclass
class TrimLoop:
    """A closed loop in the face's (u, v) parameter space, as consecutive segments.
    Outer loops run counter-clockwise, holes clockwise (in (u, v))."""

    segments: list[CurveSegment]
    is_outer: bool


QUADRIC_KINDS = ("plane", "cylinder", "cone", "sphere", "torus")


@dataclass(frozen=True)
class Quadric:
    """The exact surface of a face that is a plane, circular cylinder, circular cone or
    sphere, or a torus (no quadric, but solved alike: a quartic), in OpenCASCADE's
    parametrisation over the frame `frame` = (O, X, Y, Z) (rows; Y as given, so a
    left-handed frame is fine):

        plane     P = O + u X + v Y
        cylinder  P = O + R (cos u X + sin u Y) + v Z
        cone      P = O + (R + v sin a) (cos u X + sin u Y) + v cos a Z
        sphere    P = O + R cos v (cos u X + sin u Y) + R sin v Z
        torus     P = O + (R + r cos v) (cos u X + sin u Y) + r sin v Z

    Rays meet such a face in closed form (illustrator/kernel/quadric.hpp); its patches are
    the exact conversion of the same surface and serve everything else."""

    kind: str  # one of QUADRIC_KINDS
    frame: np.ndarray  # (4, 3)
    radius: float = 0.0  # R
    semi_angle: float = 0.0  # the cone's a
    minor_radius: float = 0.0  # the torus's r

    def __post_init__(self) -> None:
        if self.kind not in QUADRIC_KINDS:
            raise ValueError(f"quadric kind must be one of {QUADRIC_KINDS}, got {self.kind!r}")
        object.__setattr__(self, "frame", np.asarray(self.frame, dtype=np.float64).reshape(4, 3))


@dataclass
class Face:
    """One B-rep face: its patches, its trim loops, and where it comes from.

    `reversed` says the face's outward normal is -(dS/du x dS/dv). `conversion_error`
    is the largest distance between patches and the source surface: 0 where the
    conversion is exact, the approximation's bound where it is not. `tolerance` is the
    source's own precision for the face and its edges (CAD files carry one; 0 if none):
    ray hits this close to a trim loop count as on the face, so shared edges never leak.
    """

    patches: list[Patch]
    loops: list[TrimLoop]
    surface_type: str
    body: int
    reversed: bool = False
    name: str | None = None
    color: tuple[float, float, float] | None = None
    conversion_error: float = 0.0
    tolerance: float = 0.0  # 3D distance within which the source says its trims are right
    quadric: Quadric | None = None  # the exact surface, where it is a quadric rays solve directly


@dataclass
class Edge:
    """A model edge: 3D rational Bezier segments, the one or two faces it bounds, and
    whether they meet smoothly (G1) along it. A seam bounds one face on both sides."""

    segments: list[CurveSegment]
    faces: tuple[int, ...]
    smooth: bool = False
    seam: bool = False  # the closing seam of a periodic face: not a drawing line
    conversion_error: float = 0.0
    # For a curve where two bodies pass through each other (Scene.intersections): the
    # two bodies. Model edges leave it empty.
    bodies: tuple[int, ...] = ()


@dataclass
class Body:
    name: str | None = None
    color: tuple[float, float, float] | None = None  # sRGB in [0, 1]
    material: Material | None = None  # None: diffuse


@dataclass
class Metaballs:
    """Blobs with Wyvill's degree-6 field: sum_i q_i C(|x - c_i| / R_i) = threshold.
    The surface is one body of the scene (`body`, an index into Scene.bodies)."""

    centers: np.ndarray  # (k, 3)
    radii: np.ndarray  # (k,)
    densities: np.ndarray  # (k,), negative allowed
    threshold: float
    body: int = 0

    def __post_init__(self) -> None:
        self.centers = np.asarray(self.centers, dtype=np.float64).reshape(-1, 3)
        self.radii = np.asarray(self.radii, dtype=np.float64).reshape(-1)
        self.densities = np.asarray(self.densities, dtype=np.float64).reshape(-1)


@dataclass
class Scene:
    """Everything a drawing or a plate of one model needs."""

    faces: list[Face] = field(default_factory=list)
    edges: list[Edge] = field(default_factory=list)
    bodies: list[Body] = field(default_factory=list)
    metaballs: Metaballs | None = None
    source: str | None = None
    # Curves where bodies pass through each other: drawing lines that are no model edge.
    intersections: list[Edge] = field(default_factory=list)
    # A scene file's lights, ground and view for plates (None: the renderer's defaults).
    stage: Stage | None = None
    # Acceleration structures, built on the first query and kept: a Scene is not changed
    # after it is queried.
    _ray_scene: object = field(default=None, init=False, repr=False, compare=False)
    _body_table: object = field(default=None, init=False, repr=False, compare=False)
    _curved_patches: object = field(default=None, init=False, repr=False, compare=False)
    # (content_key(), value): importers append faces, edges and intersections after
    # creating the scene, and a query made in between must not stick.
    _model_lines: tuple = field(default=(None, None), init=False, repr=False, compare=False)
    _bounding_box: tuple = field(default=(None, None), init=False, repr=False, compare=False)

    def content_key(self) -> tuple:
        """What the cached model lines and box depend on, cheap to compare."""
        return len(self.faces), len(self.edges), len(self.intersections), id(self.metaballs)

    def bounding_box(self) -> np.ndarray:
        """(2, 3) array [min, max] over all control points and balls (which bound the
        geometry, since weights are positive). Computed once: every drawing and ray
        batch scales its tolerances by it, and gathering the points of every patch
        took longer than a small drawing's kernel work."""
        key, box = self._bounding_box
        if key != self.content_key():
            points = [p.control_points[..., :3].reshape(-1, 3) / p.control_points[..., 3].reshape(-1, 1)
                      for f in self.faces for p in f.patches]
            if self.metaballs is not None and len(self.metaballs.radii):
                r = self.metaballs.radii[:, None]
                points += [self.metaballs.centers - r, self.metaballs.centers + r]
            if not points:
                return np.zeros((2, 3))
            allp = np.concatenate(points)
            box = np.stack([allp.min(axis=0), allp.max(axis=0)])
            box.flags.writeable = False
            self._bounding_box = (self.content_key(), box)
        return box

    def diagonal(self) -> float:
        lo, hi = self.bounding_box()
        return float(np.linalg.norm(hi - lo))

    @property
    def patch_count(self) -> int:
        return sum(len(f.patches) for f in self.faces)

    def intersect(self, origins, directions, t_min=0.0, t_max=np.inf, any_hit: bool = False):
        """Nearest hits of rays o + t d with t_min < t < t_max on the trimmed patches and
        the metaballs (or, with any_hit, any hit: for shadow rays). See
        `illustrator.rays.intersect`."""
        from .rays import intersect

        return intersect(self, origins, directions, t_min, t_max, any_hit)

    def intersect_all(self, origins, directions, t_min=0.0, t_max=np.inf):
        """Every hit of each ray in (t_min, t_max); see `illustrator.rays.intersect_all`."""
        from .rays import intersect_all

        return intersect_all(self, origins, directions, t_min, t_max)
