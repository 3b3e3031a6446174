"""Checks of `Scene.intersect` against OpenCASCADE and against topology.

The ray tests run these at reduced counts; `illustrate bench ray-checks`
(ray_check_runs.py) runs them at the issue's full counts (10^4 rays per file against
OCC, 10^6 lines per closed solid).

- `occ_model(source)`: a Scene together with its OCC faces in the Scene's face order.
- `occ_agreement(model, origins, directions)`: our first hits against
  `IntCurvesFace_ShapeIntersector`'s on the same rays, with ties on shared edges told
  apart from disagreements.
- `leak_check(scene, lines, sides=...)`: full lines through a closed solid must cross
  its boundary an even number of times; the lines that do not.
- `watertight_bodies`, `closed_solid_checks`, `kernel_leaks`: the bodies parity can
  judge, their random and boundary lines walked, and the violations OCC does not share.
- `random_rays`, `aimed_rays`, `random_lines`, `boundary_lines`: the rays and lines.

Every length here is relative to the model's size (its bounding-box diagonal), so the
checks mean the same on a 5 mm connector and a 2 m frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Surface
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepClass3d import BRepClass3d_SolidClassifier
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepGProp import BRepGProp_Face
from OCP.BRepTools import BRepTools
from OCP.BRepTopAdaptor import BRepTopAdaptor_FClass2d
from OCP.Geom import Geom_Line
from OCP.GeomAPI import GeomAPI_IntCS
from OCP.gp import gp_Dir, gp_Lin, gp_Pnt, gp_Pnt2d, gp_Vec
from OCP.IntCurvesFace import IntCurvesFace_ShapeIntersector
from OCP.TopAbs import TopAbs_EDGE, TopAbs_IN, TopAbs_OUT, TopAbs_SHELL, TopAbs_SOLID, TopAbs_VERTEX
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Compound, TopoDS_Shape
from OCP.TopTools import TopTools_IndexedMapOfShape

from ..scene import Scene

# Our t and OCC's agree within this fraction of the model size (the bound).
RELATIVE_T_TOLERANCE = 1e-9

# A first-hit face that differs from OCC's is a tie on a shared edge when both hit points
# lie this close (fraction of the model size, or the faces' own tolerance if larger) to
# the boundary of both faces: there either face is right.
RELATIVE_TIE_DISTANCE = 1e-6

# OCC's intersector gets this fraction of the model size as its tolerance.
RELATIVE_OCC_TOLERANCE = 1e-10

# Walking a line through its hits, hits each closer than this fraction of the model size
# to the one before are one cluster, which counts as one crossing. The step must be far
# above the error of one hit's t (1e-9 of the size at worst, bounded by the OCC test;
# hits of two faces at one shared edge point differ by about that), so that a crossing
# of a seam or an edge counts once; and far below the gap between two real crossings (a
# wall of a part is > 1e-4 of its size; a random line's two crossings near a tangency
# come closer than 1e-7 only when it passes within ~1e-14 of the size from tangent,
# which random lines never do). A cluster of hits in both senses is a line through a
# vertex or an edge, where it may cross once, or leave and enter again at one point
# (Hall_Effect body 4: out through a plane, in through another and a cylinder 4e-13
# later), and which of its hits come first is within their error: there the solid's
# sides tell (SolidSides), two crossings where the line is on one side before and after.
RELATIVE_WALK_STEP = 1e-7

# A line stops being walked after this many crossings (a guard, never reached by a
# sound kernel on our models: more would be reported as a violation).
MAX_CROSSINGS = 200

# Boundary lines: the points p -+ eps d on either side of the aimed point are
# classified by OCC; eps is this fraction of the model size.
RELATIVE_SIDE_STEP = 1e-6


# ---------------------------------------------------------------------------------------
# The model on both sides


@dataclass
class OccModel:
    """A Scene and the OCC faces it was made from: `faces[i]` is `scene.faces[i]`;
    `bodies[b]` the OCC shape of `scene.bodies[b]`."""

    scene: Scene
    faces: list
    bodies: list
    shape: TopoDS_Compound
    size: float = field(init=False)

    def __post_init__(self) -> None:
        self.size = self.scene.diagonal()


def _parts_of(source):
    from importers import occ_files
    from importers.occ_shapes import PartInput

    if isinstance(source, (str, Path)):
        path = Path(source)
        reader = {".step": occ_files.read_step, ".stp": occ_files.read_step,
                  ".iges": occ_files.read_iges, ".igs": occ_files.read_iges,
                  ".brep": occ_files.read_brep, ".brp": occ_files.read_brep}[path.suffix.lower()]
        return reader(path), str(path)
    shape = occ_files.shape_of(source)
    if shape is None:
        raise TypeError(f"not a model: {type(source).__name__}")
    return [PartInput(shape)], type(source).__name__


def scene_faces(parts) -> tuple[list, list]:
    """OCC faces and bodies in the Scene's order, by the iterator `scene_from_parts`
    itself walks (`importers.occ_shapes.walk_bodies`)."""
    from importers.occ_shapes import walk_bodies

    faces, bodies = [], []
    for body in walk_bodies(parts):
        bodies.append(body.shape)
        faces.extend(TopoDS.Face_s(body.faces.FindKey(k)) for k in range(1, body.faces.Extent() + 1))
    return faces, bodies


def occ_model(source) -> OccModel:
    """Import a file or shape once, keeping OCC's faces in the Scene's order."""
    import warnings

    from importers.occ_compound import compound
    from importers.occ_shapes import scene_from_parts

    parts, name = _parts_of(source)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = scene_from_parts(parts, source=name)
    faces, bodies = scene_faces(parts)
    if len(faces) != len(scene.faces):
        raise AssertionError(f"{len(faces)} OCC faces but {len(scene.faces)} scene faces")
    return OccModel(scene, faces, bodies, compound(bodies))


def body_scene(scene: Scene, body: int) -> Scene:
    """A Scene of one body's faces alone (edges are not needed by ray queries)."""
    return Scene(faces=[f for f in scene.faces if f.body == body], bodies=[scene.bodies[body]],
                 source=scene.source)


def is_closed_solid(shape: TopoDS_Shape) -> bool:
    """A valid OCC solid all of whose shells are closed (every edge bounds two faces)."""
    if shape.IsNull() or shape.ShapeType() != TopAbs_SOLID:
        return False
    if not BRepCheck_Analyzer(shape).IsValid():
        return False
    explorer = TopExp_Explorer(shape, TopAbs_SHELL)
    shells = 0
    while explorer.More():
        if not BRep_Tool.IsClosed_s(explorer.Current()):
            return False
        shells += 1
        explorer.Next()
    return shells > 0


def closed_bodies(model: OccModel) -> list[int]:
    """Indices of the model's bodies that are closed solids."""
    return [b for b, shape in enumerate(model.bodies) if is_closed_solid(shape)]


# ---------------------------------------------------------------------------------------
# Rays and lines


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=1)[:, None]


def _random_directions(n: int, rng) -> np.ndarray:
    while True:
        d = rng.normal(size=(n, 3))
        norms = np.linalg.norm(d, axis=1)
        if np.all(norms > 1e-3):
            return d / norms[:, None]


def random_rays(scene: Scene, n: int, rng, grow: float = 0.2) -> tuple[np.ndarray, np.ndarray]:
    """Origins uniform in the bounding box grown by `grow` of its diagonal on every side
    (inside the solids too), unit directions uniform on the sphere."""
    lo, hi = scene.bounding_box()
    pad = grow * np.linalg.norm(hi - lo)
    return rng.uniform(lo - pad, hi + pad, (n, 3)), _random_directions(n, rng)


def face_points(face, n: int, rng, tries: int = 50) -> np.ndarray:
    """Up to n points of an OCC face, uniform in its parameter box, inside its trims."""
    u0, u1, v0, v1 = BRepTools.UVBounds_s(face)
    surface = BRepAdaptor_Surface(face, True)
    classifier = BRepTopAdaptor_FClass2d(face, 1e-9 * max(u1 - u0, v1 - v0, 1e-300))
    points = []
    for _ in range(tries):
        uv = rng.uniform([u0, v0], [u1, v1], (n, 2))
        for u, v in uv:
            if classifier.Perform(gp_Pnt2d(u, v)) == TopAbs_IN:
                p = surface.Value(u, v)
                points.append((p.X(), p.Y(), p.Z()))
                if len(points) == n:
                    return np.array(points)
    return np.array(points).reshape(-1, 3)


def aimed_rays(model: OccModel, n: int, rng, distance: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Rays from random points `distance` model sizes outside the box's centre, aimed at
    random points of faces drawn uniformly (so small faces are hit as often as large)."""
    lo, hi = model.scene.bounding_box()
    centre = 0.5 * (lo + hi)
    targets, found = [], 0
    for _ in range(10):  # faces with no point found are made up for by others
        counts = np.bincount(rng.integers(0, len(model.faces), n - found), minlength=len(model.faces))
        for f, k in enumerate(counts):
            if k:
                points = face_points(model.faces[f], int(k), rng)
                targets.append(points)
                found += len(points)
        if found >= n:
            break
    targets = np.concatenate(targets)[:n] if targets else np.zeros((0, 3))
    origins = centre + (0.5 + distance) * model.size * _random_directions(len(targets), rng)
    return origins, _unit(targets - origins)


def random_lines(scene: Scene, n: int, rng, grow: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Full lines through two random points of the grown bounding box, as rays from
    outside the box (two diagonals back from the first point) along unit directions."""
    lo, hi = scene.bounding_box()
    size = np.linalg.norm(hi - lo)
    pad = grow * size
    a = rng.uniform(lo - pad, hi + pad, (n, 3))
    b = rng.uniform(lo - pad, hi + pad, (n, 3))
    d = b - a
    short = np.linalg.norm(d, axis=1) < 1e-9 * size
    d[short] = _random_directions(int(short.sum()), rng)
    d = _unit(d)
    return a - 2.0 * size * d, d


def lines_through(points: np.ndarray, size: float, rng) -> tuple[np.ndarray, np.ndarray]:
    """Lines through the given points in random directions, as rays from two model sizes
    back."""
    d = _random_directions(len(points), rng)
    return points - 2.0 * size * d, d


def boundary_points(shape: TopoDS_Shape, n: int, rng, kind: str) -> np.ndarray:
    """n points exactly on the shape's edges (kind "edge": random parameters on random
    non-degenerate edges) or at its vertices (kind "vertex", each vertex in turn)."""
    if kind == "vertex":
        index = TopTools_IndexedMapOfShape()
        TopExp.MapShapes_s(shape, TopAbs_VERTEX, index)
        pts = []
        for k in range(1, index.Extent() + 1):
            p = BRep_Tool.Pnt_s(TopoDS.Vertex_s(index.FindKey(k)))
            pts.append((p.X(), p.Y(), p.Z()))
        pts = np.array(pts).reshape(-1, 3)
        return pts[np.arange(n) % len(pts)] if len(pts) else pts
    index = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(shape, TopAbs_EDGE, index)
    curves = []
    for k in range(1, index.Extent() + 1):
        edge = TopoDS.Edge_s(index.FindKey(k))
        if not BRep_Tool.Degenerated_s(edge):
            curves.append(BRepAdaptor_Curve(edge))
    pts = []
    for c in rng.integers(0, len(curves), n):
        curve = curves[c]
        p = curve.Value(rng.uniform(curve.FirstParameter(), curve.LastParameter()))
        pts.append((p.X(), p.Y(), p.Z()))
    return np.array(pts).reshape(-1, 3)


def bernstein(n: int, s: np.ndarray) -> np.ndarray:
    """(len(s), n + 1) Bernstein basis values."""
    from math import comb

    s = np.asarray(s, dtype=np.float64)[:, None]
    k = np.arange(n + 1)[None, :]
    return np.array([comb(n, i) for i in range(n + 1)]) * s**k * (1 - s) ** (n - k)


def patch_points(control_points: np.ndarray, s, t) -> np.ndarray:
    """Points of a rational Bezier patch (homogeneous control points (m+1, n+1, 4))."""
    m, n = control_points.shape[0] - 1, control_points.shape[1] - 1
    h = np.einsum("ki,kj,ijc->kc", bernstein(m, s), bernstein(n, t), control_points)
    return h[:, :3] / h[:, 3:]


def patch_seam_points(scene: Scene, n: int, rng) -> np.ndarray:
    """n points on the boundaries of random patches (where neighbouring patches of one
    face meet, and where faces meet): a random side, a random parameter along it."""
    patches = [p for f in scene.faces for p in f.patches]
    pts = []
    for k, side, r in zip(rng.integers(0, len(patches), n), rng.integers(0, 4, n), rng.uniform(0, 1, n)):
        s, t = [(0.0, r), (1.0, r), (r, 0.0), (r, 1.0)][side]
        pts.append(patch_points(patches[k].control_points, [s], [t])[0])
    return np.array(pts).reshape(-1, 3)


def crossing_lines(solid: TopoDS_Shape, points: np.ndarray, size: float, rng,
                   tries: int = 8) -> tuple[np.ndarray, np.ndarray, int]:
    """Lines through boundary points in random directions that cross the boundary there:
    OCC classifies p - eps d and p + eps d, one inside and one outside (a line that only
    touches an edge from outside, or stays inside past a concave one, has no crossing
    there to count). Up to `tries` directions per point; also returns how many points
    found none."""
    eps = RELATIVE_SIDE_STEP * size
    classifier = BRepClass3d_SolidClassifier(solid)
    tol = 1e-3 * eps
    origins, directions, failed = [], [], 0
    for p in points:
        for _ in range(tries):
            d = _random_directions(1, rng)[0]
            states = []
            for q in (p - eps * d, p + eps * d):
                classifier.Perform(gp_Pnt(*q), tol)
                states.append(classifier.State())
            if {states[0], states[1]} == {TopAbs_IN, TopAbs_OUT}:
                origins.append(p - 2.0 * size * d)
                directions.append(d)
                break
        else:
            failed += 1
    return np.array(origins).reshape(-1, 3), np.array(directions).reshape(-1, 3), failed


def boundary_lines(model: OccModel, body: int, n: int, rng, kind: str):
    """n lines (or a few fewer) crossing the body's boundary exactly at its edges or
    vertices (see `crossing_lines`)."""
    points = boundary_points(model.bodies[body], n, rng, kind)
    o, d, _ = crossing_lines(model.bodies[body], points, model.size, rng)
    return o, d


# ---------------------------------------------------------------------------------------
# Leaks


@dataclass(frozen=True)
class LeakReport:
    lines: int
    crossings: np.ndarray  # per line
    violations: np.ndarray  # indices of lines with an odd count (or MAX_CROSSINGS)
    step: float  # the walk's step: hits closer than this are one cluster (RELATIVE_WALK_STEP)

    @property
    def count(self) -> int:
        return len(self.violations)


class SolidSides:
    """Which points lie inside a solid, by OCC's classifier: the oracle for clusters of
    hits in both senses (RELATIVE_WALK_STEP). A point ON the boundary counts as inside."""

    def __init__(self, solid: TopoDS_Shape, size: float):
        self.classifier = BRepClass3d_SolidClassifier(solid)
        self.tolerance = 1e-3 * RELATIVE_SIDE_STEP * size

    def inside(self, points: np.ndarray) -> np.ndarray:
        states = []
        for q in points:
            self.classifier.Perform(gp_Pnt(*q), self.tolerance)
            states.append(self.classifier.State() != TopAbs_OUT)
        return np.array(states, dtype=bool)


def mixed_cluster_senses(sides: SolidSides, before: np.ndarray, after: np.ndarray) -> list[list[bool]]:
    """The crossings (True: entering) of clusters of hits in both senses, from the
    solid's sides at a point of each line before and after its cluster: one where they
    differ, a leaving and an entering (or the reverse) where they agree."""
    inside0, inside1 = sides.inside(before).tolist(), sides.inside(after).tolist()
    return [[b] if a != b else [not a, a] for a, b in zip(inside0, inside1)]


def walk_lines(scene: Scene, origins, directions, step: float | None = None,
               max_crossings: int = MAX_CROSSINGS, sides: SolidSides | None = None) -> tuple[np.ndarray, list]:
    """Crossing counts of the rays (unit directions, from outside the solid) through all
    their hits: each next query starts at the last hit, and hits each within `step`
    (default RELATIVE_WALK_STEP of the model size) of the one before are a cluster, one
    crossing, or by the solid's `sides` one or two where its hits cross in both senses
    (mixed_cluster_senses; without `sides`, one). Returns the counts and, per query,
    (indices, t) of the rays whose hit began a cluster."""
    o = np.ascontiguousarray(origins, dtype=np.float64)
    d = np.ascontiguousarray(directions, dtype=np.float64)
    if step is None:
        step = RELATIVE_WALK_STEP * scene.diagonal()
    # A point this far along a line before its first cluster or after its last is off
    # the model's bounding box, outside.
    far = 2.0 * scene.diagonal()
    n = len(o)
    counts = np.zeros(n, dtype=np.int64)
    t_min = np.zeros(n)
    # Each line's open cluster (senses: bit 0 entering, bit 1 leaving; 0 for none)
    # and the end of the one before it.
    first, last, before = np.full(n, np.nan), np.full(n, -np.inf), np.full(n, -np.inf)
    senses = np.zeros(n, dtype=np.int8)

    def close(k, after):
        """Count the open clusters of lines k, the next ones starting at `after`."""
        keep = senses[k] != 0
        k, after = k[keep], after[keep]
        counts[k] += 1
        mixed = senses[k] == 3
        if sides is not None and mixed.any():
            m = k[mixed]
            t0 = np.where(np.isfinite(before[m]), 0.5 * (before[m] + first[m]), first[m] - far)
            t1 = np.where(np.isfinite(after[mixed]), 0.5 * (last[m] + after[mixed]), last[m] + far)
            found = mixed_cluster_senses(sides, o[m] + t0[:, None] * d[m], o[m] + t1[:, None] * d[m])
            counts[m] += np.array([len(c) for c in found]) - 1
        before[k] = last[k]
        senses[k] = 0

    active = np.arange(n)
    trail = []
    for _ in range(2 * max_crossings):  # a cluster's repeated hits take queries too
        if not len(active):
            break
        hits = scene.intersect(o[active], d[active], t_min[active])
        close(active[~hits.hit], np.full(int(np.count_nonzero(~hits.hit)), np.inf))
        active, t = active[hits.hit], hits.t[hits.hit]
        sense = np.where(np.einsum("ij,ij->i", hits.normal[hits.hit], d[active]) < 0.0, 1, 2).astype(np.int8)
        new = t - last[active] > step
        close(active[new], t[new])
        first[active[new]] = t[new]
        trail.append((active[new], t[new]))
        senses[active] |= sense
        last[active] = t_min[active] = t
        active = active[counts[active] < max_crossings]
    open_ = np.flatnonzero(senses != 0)
    close(open_, np.full(len(open_), np.inf))
    return counts, trail


def leak_check(scene: Scene, lines, rng=None, step: float | None = None,
               sides: SolidSides | None = None) -> LeakReport:
    """Walk the lines (a count of `random_lines` drawn with rng, or (origins, unit
    directions) from outside) and report those with an odd number of crossings (the
    solid's `sides` count clusters of hits in both senses: walk_lines)."""
    if isinstance(lines, (int, np.integer)):
        lines = random_lines(scene, int(lines), rng if rng is not None else np.random.default_rng())
    origins, directions = lines
    if step is None:
        step = RELATIVE_WALK_STEP * scene.diagonal()
    counts, _ = walk_lines(scene, origins, directions, step, sides=sides)
    bad = np.flatnonzero((counts % 2 == 1) | (counts >= MAX_CROSSINGS))
    return LeakReport(len(counts), counts, bad, step)


# The lines a closed body is shot with: random ones, and those through points of each
# kind of boundary (its B-rep edges and vertices, the seams between its patches).
BOUNDARY_KINDS = ("edge", "vertex", "seam")
LINE_KINDS = ("random", *BOUNDARY_KINDS)
# OCC's own parity on this many random lines decides that a closed body is watertight
# (watertight_bodies): on a body it finds gaps in, parity tells nothing about our kernel.
WATERTIGHT_LINES = 100


@dataclass(frozen=True)
class BodyLeaks:
    """One set of lines walked through closed body `body` of a model: `kind` is one of
    LINE_KINDS."""

    body: int
    kind: str
    report: LeakReport
    origins: np.ndarray
    directions: np.ndarray


def watertight_bodies(model: OccModel, lines: int, rng) -> list[int]:
    """The bodies that OCC's checks call closed solids and that OCC's own intersector
    crosses an even number of times on every one of `lines` random lines (some solids of
    the shared data are closed topologically but have gaps: there OCC's crossing counts
    are odd too, and parity says nothing about our kernel)."""
    return [b for b in closed_bodies(model) if occ_watertight(model.bodies[b], model.size, lines, rng)]


def closed_solid_checks(model: OccModel, bodies: list[int], lines: int, boundary: int, rng,
                        batch: int = 250_000) -> list[BodyLeaks]:
    """Leak reports for each of `bodies`: `lines` random lines (walked `batch` at a time,
    a report each) and, per boundary kind, lines through `boundary` points of its edges,
    its vertices and the seams between its patches, in directions that cross there."""
    out = []
    for b in bodies:
        scene, sides = body_scene(model.scene, b), SolidSides(model.bodies[b], model.size)
        left = lines
        while left > 0:
            o, d = random_lines(scene, min(batch, left), rng)
            out.append(BodyLeaks(b, "random", leak_check(scene, (o, d), sides=sides), o, d))
            left -= len(o)
        for kind in BOUNDARY_KINDS:
            if kind == "seam":
                points = patch_seam_points(scene, boundary, rng)
            else:
                points = boundary_points(model.bodies[b], boundary, rng, kind)
            bo, bd, _ = crossing_lines(model.bodies[b], points, model.size, rng, tries=2)
            if len(bo):
                out.append(BodyLeaks(b, kind, leak_check(scene, (bo, bd), sides=sides), bo, bd))
    return out


@dataclass(frozen=True)
class KernelLeaks:
    """Of a body's odd lines (kernel_leaks): those OCC's intersector crosses in good
    order, an even number of times with senses alternating in and out, per line set
    (the kernel's leaks), and how many OCC crosses otherwise: `data_gaps` an odd number
    of times (a geometric gap of the body along the line), `data_overlaps` an even
    number but with two entries or two exits in a row (the body overlaps itself there,
    and no crossing count is right). Both are faults of the data, not of the kernel.
    `occ_misses`: lines OCC's intersector crosses in good order, but where it misses a
    crossing of ours that OCC's exact line/surface intersector and its face classifier
    confirm (occ_missed_crossing): OCC's count cannot judge ours there."""

    ours_only: list[tuple[BodyLeaks, list[int]]]
    data_gaps: int
    data_overlaps: int
    occ_misses: int


def kernel_leaks(model: OccModel, results: list[BodyLeaks]) -> KernelLeaks:
    """Sort the violations of each line set by what OCC's intersector sees on the same
    lines, at our walk's step (KernelLeaks)."""
    ours_only, gaps, overlaps, misses = [], 0, 0, 0
    for r in results:
        if not r.report.count:
            continue
        bad = r.report.violations
        # OCC's hits are merged at our walk's step (the body's, not the model's): at a
        # coarser one, two faces overlapping by more than their tolerance are one
        # crossing to OCC and two to us.
        senses = occ_line_senses(model.bodies[r.body], r.origins[bad], r.directions[bad], model.size,
                                 r.report.step)
        ours = []
        for i, entering in zip(bad, senses):
            if len(entering) % 2:
                gaps += 1
            elif not all(e == (k % 2 == 0) for k, e in enumerate(entering)):
                overlaps += 1
            elif occ_missed_crossing(model, r.body, r.origins[i], r.directions[i], r.report.step):
                misses += 1
            else:
                ours.append(int(i))
        if ours:
            ours_only.append((r, ours))
    return KernelLeaks(ours_only, gaps, overlaps, misses)


def occ_missed_crossing(model: OccModel, body: int, origin, direction, step: float) -> bool:
    """Does our walk along the line count a hit on a face that OCC's intersector does not
    meet there (within `step`), where OCC's exact line/surface intersection
    (GeomAPI_IntCS) meets the face's surface and its classifier puts the point strictly
    inside the face (Gemini body 5: B-spline 54 met 1.7 mm inside its trims, which
    IntCurvesFace_ShapeIntersector does not see)?"""
    faces = [k for k, f in enumerate(model.scene.faces) if f.body == body]
    scene = body_scene(model.scene, body)
    o, d = np.array([origin], dtype=np.float64), np.array([direction], dtype=np.float64)
    line = gp_Lin(gp_Pnt(*origin), gp_Dir(*direction))
    x = IntCurvesFace_ShapeIntersector()
    x.Load(model.bodies[body], RELATIVE_OCC_TOLERANCE * model.size)
    x.Perform(line, 0.0, 1e3 * model.size)
    occ = [(x.WParameter(k), x.Face(k)) for k in range(1, x.NbPnt() + 1)]
    t_min = 0.0
    for _ in range(MAX_CROSSINGS):
        h = scene.intersect(o, d, t_min)
        if not h.hit[0]:
            return False
        t, face = float(h.t[0]), model.faces[faces[int(h.face[0])]]
        t_min = t
        if any(abs(t - w) <= step and face.IsSame(f) for w, f in occ):
            continue
        found = GeomAPI_IntCS(Geom_Line(line), BRep_Tool.Surface_s(face))
        classifier = BRepTopAdaptor_FClass2d(face, RELATIVE_OCC_TOLERANCE * model.size)
        for k in range(1, found.NbPoints() + 1 if found.IsDone() else 1):
            u, v, w = found.Parameters(k)
            if abs(w - t) <= step and classifier.Perform(gp_Pnt2d(u, v)) == TopAbs_IN:
                return True
    return False


def occ_line_senses(shape: TopoDS_Shape, origins, directions, size: float, step: float) -> list[list[bool]]:
    """Per line, OCC's crossings in order, each True where it enters the shape (its
    face's outward normal against the direction); hits each closer than `step` to the
    one before are a cluster, counted as in `walk_lines` (one crossing in its hits'
    sense, or by the shape's sides where they cross in both)."""
    x = IntCurvesFace_ShapeIntersector()
    x.Load(shape, RELATIVE_OCC_TOLERANCE * size)
    sides = SolidSides(shape, size)
    out = []
    for o, d in zip(origins, directions):
        x.Perform(gp_Lin(gp_Pnt(*o), gp_Dir(*d)), 0.0, 1e3 * size)
        hits = []
        for k in range(1, x.NbPnt() + 1):
            point, normal = gp_Pnt(), gp_Vec()
            BRepGProp_Face(x.Face(k)).Normal(x.UParameter(k), x.VParameter(k), point, normal)
            hits.append((x.WParameter(k), bool(normal.X() * d[0] + normal.Y() * d[1] + normal.Z() * d[2] < 0.0)))
        hits.sort()
        clusters = []  # [first t, last t, senses]
        for t, entering in hits:
            if clusters and t - clusters[-1][1] <= step:
                clusters[-1][1] = t
                clusters[-1][2].add(entering)
            else:
                clusters.append([t, t, {entering}])
        senses = []
        for k, (t0, t1, found) in enumerate(clusters):
            if len(found) == 1:
                senses += list(found)
                continue
            far = 2.0 * size
            before = 0.5 * (clusters[k - 1][1] + t0) if k > 0 else t0 - far
            after = 0.5 * (t1 + clusters[k + 1][0]) if k + 1 < len(clusters) else t1 + far
            senses += mixed_cluster_senses(sides, np.array([o + before * d]), np.array([o + after * d]))[0]
        out.append(senses)
    return out


def occ_line_crossings(shape: TopoDS_Shape, origins, directions, size: float,
                       step: float | None = None) -> np.ndarray:
    """OCC's count of distinct crossings of each ray with the shape (clusters of hits
    closer than `step`, default RELATIVE_WALK_STEP of `size`, counted as in
    `walk_lines`)."""
    step = RELATIVE_WALK_STEP * size if step is None else step
    return np.array([len(s) for s in occ_line_senses(shape, origins, directions, size, step)], dtype=np.int64)


def occ_watertight(shape: TopoDS_Shape, size: float, lines: int, rng) -> bool:
    """Whether OCC itself sees the body as watertight: every one of `lines` random lines
    crosses it an even number of times by OCC's intersector. A solid can pass OCC's
    topological checks and still have geometric gaps (faces whose trims do not meet
    within tolerance); there the parity test says nothing about our kernel."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    lo, hi = np.array(box.CornerMin().Coord()), np.array(box.CornerMax().Coord())
    pad = 0.1 * np.linalg.norm(hi - lo)
    a, b = rng.uniform(lo - pad, hi + pad, (lines, 3)), rng.uniform(lo - pad, hi + pad, (lines, 3))
    d = _unit(b - a + 1e-300)
    counts = occ_line_crossings(shape, a - 2.0 * size * d, d, size)
    return bool(np.all(counts % 2 == 0))


# ---------------------------------------------------------------------------------------
# Agreement with OCC


class OccFailed(RuntimeError):
    """OCC's intersector raised on a ray."""


class OccRays:
    """`IntCurvesFace_ShapeIntersector` on the model's faces; faces as Scene indices."""

    def __init__(self, model: OccModel, tolerance: float | None = None):
        self.model = model
        self.tolerance = RELATIVE_OCC_TOLERANCE * model.size if tolerance is None else tolerance
        self.intersector = IntCurvesFace_ShapeIntersector()
        self.intersector.Load(model.shape, self.tolerance)
        self.index = TopTools_IndexedMapOfShape()
        for f in model.faces:
            self.index.Add(f)

    def hits(self, o, d, t_min: float = 0.0, t_max: float = np.inf) -> tuple[np.ndarray, np.ndarray]:
        """All hits of one ray, nearest first: (t, face)."""
        x = self.intersector
        try:
            x.Perform(gp_Lin(gp_Pnt(*o), gp_Dir(*d)), t_min, min(t_max, 1e3 * self.model.size))
        except Exception as error:  # OCC raises on some faces (Standard_NullObject)
            raise OccFailed(str(type(error).__name__)) from error
        if not x.IsDone() or x.NbPnt() == 0:
            return np.zeros(0), np.zeros(0, dtype=np.int64)
        t = np.array([x.WParameter(i) for i in range(1, x.NbPnt() + 1)])
        f = np.array([self.index.FindIndex(x.Face(i)) - 1 for i in range(1, x.NbPnt() + 1)])
        order = np.argsort(t, kind="stable")
        return t[order], f[order]


@dataclass
class Agreement:
    """Counts of how our first hits compare with OCC's; `disagreements` and
    `occ_missed` hold one dict per ray (origin, direction, both answers, the reason)."""

    rays: int = 0
    both_hit: int = 0
    both_miss: int = 0
    same_face: int = 0
    edge_ties: int = 0  # different faces, both points on both faces' boundaries
    same_t_ties: int = 0  # different faces hit at the same t (coincident faces)
    graze_ties: int = 0  # one side hits within the tie distance of the face's outline
    tolerance_ties: int = 0  # OCC's nearer hit lies outside its trims by < the face's tolerance
    occ_failed: int = 0  # OCC raised
    max_t_error: float = 0.0  # over same-face hits within tolerance, fraction of the size
    occ_missed: list = field(default_factory=list)  # ours nearer and on its face: OCC's miss
    disagreements: list = field(default_factory=list)

    def summary(self) -> str:
        return (f"{self.rays} rays: {self.both_hit} both hit, {self.both_miss} both miss, same "
                f"face {self.same_face} (max |dt| {self.max_t_error:.2g} of size), ties "
                f"{self.edge_ties} edge / {self.same_t_ties} same t / {self.graze_ties} graze / "
                f"{self.tolerance_ties} within face tolerance, "
                f"OCC missed {len(self.occ_missed)}, OCC raised {self.occ_failed}, "
                f"{len(self.disagreements)} disagreements")


class _Boundaries:
    """Distance from a point to a face's boundary edges, by OCC."""

    def __init__(self, faces):
        self.faces = faces
        self.cache = {}

    def distance(self, face: int, p) -> float:
        if face not in self.cache:
            from importers.occ_compound import compound

            edges = []
            explorer = TopExp_Explorer(self.faces[face], TopAbs_EDGE)
            while explorer.More():
                edges.append(explorer.Current())
                explorer.Next()
            self.cache[face] = compound(edges)
        vertex = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
        dist = BRepExtrema_DistShapeShape(vertex, self.cache[face])
        return dist.Value() if dist.IsDone() else np.inf


def surface_distance(face, p) -> float:
    """Distance of a point from an OCC face (its surface inside its trims)."""
    vertex = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
    dist = BRepExtrema_DistShapeShape(vertex, face)
    return dist.Value() if dist.IsDone() else np.inf


def occ_agreement(model: OccModel, origins, directions, occ: OccRays | None = None,
                  t_tolerance: float = RELATIVE_T_TOLERANCE,
                  tie_distance: float = RELATIVE_TIE_DISTANCE) -> Agreement:
    """Compare the first hits of `model.scene.intersect` with OCC's on the same rays
    (unit directions, t from 0).

    - Same face: t must agree within `t_tolerance` of the model size.
    - Different faces are a tie if OCC also meets our face at its first t within that
      tolerance (the faces coincide there), or if both first-hit points lie within the
      tie distance (`tie_distance` of the size, or twice the faces' own tolerance if
      larger) of both faces' boundaries: a shared edge, where either face is right.
    - A hit on one side and a miss on the other is a tie if the hit lies within the tie
      distance of its face's boundary (the ray grazes an outline).
    - Where our hit is nearer than OCC's first (or OCC has none) and our point lies on
      our face by OCC's own point/face distance, OCC missed a hit: `occ_missed`.
    - Where OCC's hit is nearer but lies outside its face's trims, by no more than the
      tolerance the file gives that face and its edges, OCC took a hit in the face's
      tolerance band that we (trimming more tightly) did not: a tie.
    Everything else is a disagreement, recorded with the reason; for t mismatches on one
    face, with each point's distance from the face (which side is off)."""
    occ = occ or OccRays(model)
    origins = np.asarray(origins, dtype=np.float64)
    directions = np.asarray(directions, dtype=np.float64)
    size = model.size
    ours = model.scene.intersect(origins, directions)
    bounds = _Boundaries(model.faces)
    tols = np.array([f.tolerance for f in model.scene.faces])
    report = Agreement(rays=len(origins))
    t_tol = t_tolerance * size

    def tie_dist(*faces):
        return max(tie_distance * size, 2.0 * max(tols[f] for f in faces))

    def on_face(face, p):
        return surface_distance(model.faces[face], p) <= max(t_tol, 2.0 * tols[face])

    for i, (o, d) in enumerate(zip(origins, directions)):
        try:
            t_occ, f_occ = occ.hits(o, d)
        except OccFailed:
            report.occ_failed += 1
            continue
        hit_ours = ours.face[i] >= 0
        hit_occ = len(t_occ) > 0
        fa, ta = int(ours.face[i]), float(ours.t[i])
        fb, tb = (int(f_occ[0]), float(t_occ[0])) if hit_occ else (-1, np.inf)
        record = dict(ray=i, origin=o.tolist(), direction=d.tolist(), ours=(ta, fa), occ=(tb, fb))
        if hit_ours:
            record["cos"] = float(abs(np.dot(ours.normal[i], d)))
        if not hit_ours and not hit_occ:
            report.both_miss += 1
            continue
        if hit_ours and ta < tb - t_tol and on_face(fa, o + ta * d):
            report.occ_missed.append(record)
            continue
        if hit_occ and tb < ta - t_tol:
            off = surface_distance(model.faces[fb], o + tb * d)
            if t_tol < off <= tols[fb] + t_tol:
                report.tolerance_ties += 1
                continue
        if hit_ours != hit_occ:
            t, f = (ta, fa) if hit_ours else (tb, fb)
            dist = bounds.distance(f, o + t * d)
            if dist <= tie_dist(f):
                report.graze_ties += 1
            else:
                record.update(reason="ours hits, OCC misses" if hit_ours else "OCC hits, ours misses",
                              boundary_distance=dist / size)
                report.disagreements.append(record)
            continue
        report.both_hit += 1
        dt = abs(ta - tb)
        if fa == fb:
            report.same_face += 1
            if dt > t_tol:
                face = model.faces[fa]
                record.update(reason="t differs on one face", dt=dt / size,
                              ours_off_surface=surface_distance(face, o + ta * d) / size,
                              occ_off_surface=surface_distance(face, o + tb * d) / size)
                report.disagreements.append(record)
            else:
                report.max_t_error = max(report.max_t_error, dt / size)
            continue
        near = np.abs(t_occ - tb) <= t_tol
        if np.any(f_occ[near] == fa):
            report.same_t_ties += 1
            continue
        if dt <= t_tol:
            pa, pb = o + ta * d, o + tb * d
            dists = [bounds.distance(f, p) for f in (fa, fb) for p in (pa, pb)]
            if max(dists) <= tie_dist(fa, fb):
                report.edge_ties += 1
                continue
            record.update(reason="different faces at one t, away from a shared edge",
                          boundary_distance=max(dists) / size)
        else:
            record.update(reason="different first faces", dt=dt / size,
                          occ_hits_our_face_at=[float(t) for t, f in zip(t_occ, f_occ) if f == fa],
                          ours_on_face=surface_distance(model.faces[fa], o + ta * d) / size)
        report.disagreements.append(record)
    return report
