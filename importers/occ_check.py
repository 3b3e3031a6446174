"""How exact an OCC import is: the Scene measured against OpenCASCADE's own geometry.

`measure_scene(parts, scene)` walks the OCC shapes in the order `scene_from_parts` built
the Scene from them (the shared iterators `walk_bodies` and `model_edges` of
occ_shapes), and compares, independently of the conversion code:

- faces: our rational patches at random (s, t), against BRepAdaptor_Surface(face) at
  the face parameters (u_map.to_owner(s), v_map.to_owner(t)); 3D distances relative to
  the model's bounding-box diagonal. Also whether the patch rectangles tile the face's
  UV bounds (BRepTools.UVBounds) with no gap and no overlap.
- trim loops: each loop's segments against the pcurves BRepAdaptor_Curve2d(edge, face)
  of its wire's edges (BRepTools_WireExplorer order and edge orientation) at the
  segment parameters mapped through `map.to_owner`; distances absolute in (u, v). Also
  closure (each segment's end against the next one's start) and orientation (signed
  area: outer loops > 0, holes < 0).
- edges: our 3D segments against BRepAdaptor_Curve(edge); relative to the diagonal;
  and the faces each edge bounds.
- counts: faces, non-degenerate edges and bodies as OCC counts them.

`ConversionReport.problems()` lists, as sentences, everything beyond the tolerances;
`summary()` gives the worst numbers as a dict. `parts_of(source)` gives the placed parts
`importers.load` converts, for a file (STEP, IGES, BREP) or an in-memory shape:

    parts = parts_of(path)
    report = measure_scene(parts, scene_from_parts(parts))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d, BRepAdaptor_Surface
from OCP.BRepTools import BRepTools, BRepTools_WireExplorer
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_REVERSED, TopAbs_SHELL, TopAbs_SOLID, TopAbs_WIRE
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopoDS import TopoDS
from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape, TopTools_IndexedMapOfShape

from illustrator.bernstein import basis
from illustrator.scene import CurveSegment, Face, Patch, Scene

from .occ_shapes import PartInput, model_diagonal, model_edges, walk_bodies

# Default tolerances of `problems()`: 3D deviations relative to the bounding-box
# diagonal, trim deviations and closure gaps absolute in parameter space.
FACE_TOLERANCE = 1e-9
TRIM_TOLERANCE = 1e-9
EDGE_TOLERANCE = 1e-9

# Breakpoints of patch rectangles closer than this fraction of the face's parameter
# range are one breakpoint (the tiling check); segment ends closer than this fraction
# of an edge's parameter range join (the alignment of segments to edges).
PARAMETER_MERGE = 1e-9

# Samples per curve segment (besides its two ends), and per segment for loop areas.
CURVE_SAMPLES = 6
AREA_SAMPLES = 32

# Slack on the stated conversion error of approximated geometry: OCC's approximators
# report the error at their own sample points, so that a random point may exceed it a
# little.
APPROXIMATION_SLACK = 1.5


@dataclass
class FaceCheck:
    index: int
    surface_type: str
    samples: int
    deviation: float  # largest |ours - OCC| / diagonal
    conversion_error: float  # the Face's own statement, absolute
    tiling: str | None = None  # what is wrong with the patch tiling, None if it tiles


@dataclass
class LoopCheck:
    face: int
    loop: int
    is_outer: bool
    deviation: float  # largest |ours - pcurve| in (u, v)
    closure: float  # largest gap between consecutive segments, in (u, v)
    occ_closure: float  # the same gap between OCC's own pcurves
    area: float  # signed area in (u, v)
    alignment: str | None = None  # why segments could not be matched to edges


@dataclass
class EdgeCheck:
    index: int
    deviation: float  # largest |ours - OCC| / diagonal
    faces: tuple[int, ...]  # what OCC says the edge bounds
    smooth: bool
    seam: bool
    conversion_error: float
    alignment: str | None = None


@dataclass
class ConversionReport:
    diagonal: float
    faces: list[FaceCheck] = field(default_factory=list)
    loops: list[LoopCheck] = field(default_factory=list)
    edges: list[EdgeCheck] = field(default_factory=list)
    occ_counts: dict[str, int] = field(default_factory=dict)
    scene_counts: dict[str, int] = field(default_factory=dict)

    def worst_face(self) -> FaceCheck | None:
        return max(self.faces, key=lambda f: f.deviation, default=None)

    def worst_loop(self) -> LoopCheck | None:
        return max(self.loops, key=lambda l: l.deviation, default=None)

    def worst_edge(self) -> EdgeCheck | None:
        return max(self.edges, key=lambda e: e.deviation, default=None)

    def summary(self) -> dict:
        """Worst deviations and where: a JSON-ready dict for the bench."""
        wf, wl, we = self.worst_face(), self.worst_loop(), self.worst_edge()
        return {
            "diagonal": self.diagonal,
            "face_deviation": wf.deviation if wf else 0.0, "face": wf.index if wf else None,
            "trim_deviation": wl.deviation if wl else 0.0, "trim_face": wl.face if wl else None,
            "closure": max((l.closure for l in self.loops), default=0.0),
            "edge_deviation": we.deviation if we else 0.0, "edge": we.index if we else None,
            **{f"occ_{k}": v for k, v in self.occ_counts.items()},
        }

    def problems(self, face_tolerance: float = FACE_TOLERANCE,
                 trim_tolerance: float = TRIM_TOLERANCE,
                 edge_tolerance: float = EDGE_TOLERANCE) -> list[str]:
        """Every deviation beyond the tolerances (approximated geometry: beyond its stated
        error), every tiling gap, open or misoriented loop, and count mismatch."""
        out = []
        for kind in ("faces", "edges", "bodies"):
            if self.occ_counts.get(kind) != self.scene_counts.get(kind):
                out.append(f"{kind}: OCC has {self.occ_counts.get(kind)}, "
                           f"the scene {self.scene_counts.get(kind)}")
        for f in self.faces:
            # A face's conversion_error also covers its trims: surfaces with an exact
            # form get no slack from it.
            allowed = face_tolerance
            if f.surface_type not in EXACT_SURFACES:
                allowed += APPROXIMATION_SLACK * f.conversion_error / self.diagonal
            if not f.deviation <= allowed:
                out.append(f"face {f.index} ({f.surface_type}): deviation {f.deviation:.3g} of "
                           f"the diagonal > {allowed:.3g}")
            if f.tiling:
                out.append(f"face {f.index} ({f.surface_type}): {f.tiling}")
        errors = {f.index: f.conversion_error for f in self.faces}
        for l in self.loops:
            where = f"face {l.face} loop {l.loop} ({'outer' if l.is_outer else 'hole'})"
            if l.alignment:
                out.append(f"{where}: {l.alignment}")
                continue
            allowed = trim_tolerance + APPROXIMATION_SLACK * errors.get(l.face, 0.0)
            if not l.deviation <= allowed:
                out.append(f"{where}: trim deviation {l.deviation:.3g} > {allowed:.3g}")
            if not l.closure <= trim_tolerance + l.occ_closure:
                out.append(f"{where}: open by {l.closure:.3g} (OCC's pcurves: {l.occ_closure:.3g})")
            if not (l.area > 0 if l.is_outer else l.area < 0):
                out.append(f"{where}: signed area {l.area:.3g} has the wrong sign")
        for e in self.edges:
            if e.alignment:
                out.append(f"edge {e.index}: {e.alignment}")
                continue
            allowed = edge_tolerance + APPROXIMATION_SLACK * e.conversion_error / self.diagonal
            if not e.deviation <= allowed:
                out.append(f"edge {e.index}: deviation {e.deviation:.3g} of the diagonal "
                           f"> {allowed:.3g}")
        return out


# Surface types with an exact rational form: never approximated.
EXACT_SURFACES = {"plane", "cylinder", "cone", "sphere", "torus", "bezier", "bspline"}


def patch_points(patch: Patch, s: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points (len(s), 3) of a rational patch at (s, t)."""
    m, n = patch.degree
    h = np.einsum("ni,nj,ijc->nc", basis(m, s), basis(n, t),
                  patch.control_points)
    return h[:, :3] / h[:, 3:]


def segment_points(segment: CurveSegment, s: np.ndarray) -> np.ndarray:
    """Points (len(s), d) of a rational curve segment at s."""
    h = basis(segment.degree, s) @ segment.control_points
    return h[:, :-1] / h[:, -1:]


def _xyz(p) -> np.ndarray:
    return np.array([p.X(), p.Y(), p.Z()])


def _uv(p) -> np.ndarray:
    return np.array([p.X(), p.Y()])


def curve_parameters(rng: np.random.Generator) -> np.ndarray:
    return np.concatenate([[0.0, 1.0], rng.random(CURVE_SAMPLES)])


# ---------------------------------------------------------------------------- faces

def tiling_problem(patches: list[Patch], u0: float, u1: float, v0: float, v1: float) -> str | None:
    """None if the patch rectangles cover [u0, u1] x [v0, v1] exactly once (gaps and
    overlaps are found on the grid of all breakpoints); otherwise what is wrong."""
    if not patches:
        return "no patches"

    def breakpoints(values, lo, hi):
        tol = PARAMETER_MERGE * max(hi - lo, 1e-300)
        merged = []
        for x in sorted(values):
            if not merged or x - merged[-1] > tol:
                merged.append(x)
        return np.array(merged), tol

    us = [min(p.u_map.lo, p.u_map.hi) for p in patches] + [max(p.u_map.lo, p.u_map.hi) for p in patches]
    vs = [min(p.v_map.lo, p.v_map.hi) for p in patches] + [max(p.v_map.lo, p.v_map.hi) for p in patches]
    ub, utol = breakpoints(us + [u0, u1], u0, u1)
    vb, vtol = breakpoints(vs + [v0, v1], v0, v1)
    count = np.zeros((len(ub) - 1, len(vb) - 1), dtype=np.int64)
    for p in patches:
        i0, i1 = (int(np.argmin(np.abs(ub - x))) for x in sorted((p.u_map.lo, p.u_map.hi)))
        j0, j1 = (int(np.argmin(np.abs(vb - x))) for x in sorted((p.v_map.lo, p.v_map.hi)))
        count[i0:i1, j0:j1] += 1
    inside_u = (ub[:-1] >= u0 - utol) & (ub[1:] <= u1 + utol)
    inside_v = (vb[:-1] >= v0 - vtol) & (vb[1:] <= v1 + vtol)
    inner = count[np.ix_(inside_u, inside_v)]
    if inner.size == 0:
        return f"patches miss the UV bounds [{u0:.6g}, {u1:.6g}] x [{v0:.6g}, {v1:.6g}]"
    if inner.min() == 0:
        i, j = np.argwhere(np.outer(inside_u, inside_v) & (count == 0))[0]
        return (f"gap in the patch tiling at u [{ub[i]:.6g}, {ub[i + 1]:.6g}], "
                f"v [{vb[j]:.6g}, {vb[j + 1]:.6g}] of the UV bounds "
                f"[{u0:.6g}, {u1:.6g}] x [{v0:.6g}, {v1:.6g}]")
    if inner.max() > 1:
        return f"patches overlap ({int(inner.max())} deep)"
    return None


def measure_face(shape, face: Face, index: int, samples: int, rng: np.random.Generator,
                 diagonal: float) -> FaceCheck:
    surface = BRepAdaptor_Surface(shape)
    u0, u1, v0, v1 = BRepTools.UVBounds_s(shape)
    worst, count = 0.0, 0
    per_patch = max(1, math.ceil(samples / max(1, len(face.patches))))
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    for patch in face.patches:
        st = np.concatenate([corners, rng.random((per_patch, 2))])
        ours = patch_points(patch, st[:, 0], st[:, 1])
        us, vs = patch.u_map.to_owner(st[:, 0]), patch.v_map.to_owner(st[:, 1])
        theirs = np.array([_xyz(surface.Value(float(u), float(v))) for u, v in zip(us, vs)])
        worst = max(worst, float(np.max(np.linalg.norm(ours - theirs, axis=1))))
        count += len(st)
    return FaceCheck(index, face.surface_type, count, worst / diagonal, face.conversion_error,
                     tiling_problem(face.patches, u0, u1, v0, v1))


# ---------------------------------------------------------------------------- loops

@dataclass
class _Piece:
    """One oriented edge of a wire: its pcurve and where the loop runs along it."""

    curve: BRepAdaptor_Curve2d
    start: float
    end: float

    def flipped(self) -> "_Piece":
        return _Piece(self.curve, self.end, self.start)


def wires_of(shape) -> list[tuple[bool, list[_Piece]]]:
    """The face's wires as (is_outer, oriented pcurve pieces), outer wire first, then the
    others in TopExp_Explorer order (the order of the Scene's loops)."""
    face = TopoDS.Face_s(shape)
    outer = BRepTools.OuterWire_s(face)
    found = []
    explorer = TopExp_Explorer(face, TopAbs_WIRE)
    while explorer.More():
        wire = TopoDS.Wire_s(explorer.Current())
        pieces = []
        edges = BRepTools_WireExplorer(wire, face)
        while edges.More():
            edge = edges.Current()
            curve = BRepAdaptor_Curve2d(edge, face)
            a, b = curve.FirstParameter(), curve.LastParameter()
            pieces.append(_Piece(curve, *((b, a) if edge.Orientation() == TopAbs_REVERSED else (a, b))))
            edges.Next()
        if pieces:
            found.append((wire.IsSame(outer), pieces))
        explorer.Next()
    return sorted(found, key=lambda w: not w[0])


def align(segments: list[CurveSegment], pieces: list) -> list[list[CurveSegment]] | None:
    """Split `segments` into consecutive groups, one per piece, each running along its
    piece's parameter from start to end; None if they do not."""
    groups, j = [], 0
    for piece in pieces:
        tol = PARAMETER_MERGE * max(abs(piece.end - piece.start), abs(piece.start), abs(piece.end), 1.0)
        position, group = piece.start, []
        while j < len(segments) and abs(segments[j].map.lo - position) <= tol:
            group.append(segments[j])
            position = segments[j].map.hi
            j += 1
            if abs(position - piece.end) <= tol:
                break
        if not group or abs(position - piece.end) > tol:
            return None
        groups.append(group)
    return groups if j == len(segments) else None


def signed_area(segments: list[CurveSegment]) -> float:
    s = np.linspace(0.0, 1.0, AREA_SAMPLES, endpoint=False)
    p = np.concatenate([segment_points(seg, s) for seg in segments])
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def trim_deviation(pieces: list[_Piece], groups: list[list[CurveSegment]],
                   rng: np.random.Generator) -> float:
    worst = 0.0
    for piece, group in zip(pieces, groups):
        for seg in group:
            s = curve_parameters(rng)
            ours = segment_points(seg, s)
            theirs = np.array([_uv(piece.curve.Value(float(t))) for t in seg.map.to_owner(s)])
            worst = max(worst, float(np.max(np.linalg.norm(ours - theirs, axis=1))))
    return worst


def measure_loops(shape, face: Face, index: int, rng: np.random.Generator) -> list[LoopCheck]:
    wires = wires_of(shape)
    checks = []
    if len(wires) != len(face.loops):
        return [LoopCheck(index, -1, True, 0.0, 0.0, 0.0, 1.0,
                          f"{len(face.loops)} loops for OCC's {len(wires)} wires")]
    for k, (loop, (is_outer, pieces)) in enumerate(zip(face.loops, wires)):
        area = signed_area(loop.segments)
        check = LoopCheck(index, k, loop.is_outer, 0.0, 0.0, 0.0, area)
        checks.append(check)
        if loop.is_outer != is_outer:
            check.alignment = "is_outer disagrees with BRepTools.OuterWire"
            continue
        # The Scene may run the whole loop backwards (to orient it in (u, v)). Edges
        # often share parameter ranges, so both directions may align: the one that
        # matches the geometry is the one the Scene took.
        best = None
        for used in (pieces, [p.flipped() for p in reversed(pieces)]):
            groups = align(loop.segments, used)
            if groups is not None:
                deviation = trim_deviation(used, groups, rng)
                if best is None or deviation < best[0]:
                    best = deviation, used
        if best is None:
            check.alignment = "segments do not follow the wire's edges and their parameters"
            continue
        check.deviation, used = best
        ends = np.array([segment_points(seg, np.array([0.0, 1.0])) for seg in loop.segments])
        check.closure = float(np.max(np.linalg.norm(ends[:, 1] - np.roll(ends[:, 0], -1, axis=0), axis=1)))
        occ_ends = np.array([[_uv(p.curve.Value(p.start)), _uv(p.curve.Value(p.end))] for p in used])
        check.occ_closure = float(np.max(np.linalg.norm(occ_ends[:, 1] - np.roll(occ_ends[:, 0], -1, axis=0),
                                                        axis=1)))
    return checks


# ---------------------------------------------------------------------------- edges

def measure_edge(edge, scene_edge, index: int, faces: tuple[int, ...], rng: np.random.Generator,
                 diagonal: float) -> EdgeCheck:
    curve = BRepAdaptor_Curve(edge)
    piece = _Piece(curve, curve.FirstParameter(), curve.LastParameter())
    check = EdgeCheck(index, 0.0, faces, scene_edge.smooth, scene_edge.seam, scene_edge.conversion_error)
    if tuple(sorted(scene_edge.faces)) != tuple(sorted(faces)):
        check.alignment = f"bounds faces {scene_edge.faces}, OCC says {faces}"
        return check
    groups = align(scene_edge.segments, [piece])
    if groups is None:
        check.alignment = (f"segments do not run over the curve's parameters "
                           f"[{piece.start:.9g}, {piece.end:.9g}]")
        return check
    for seg in groups[0]:
        s = curve_parameters(rng)
        ours = segment_points(seg, s)
        theirs = np.array([_xyz(curve.Value(float(t))) for t in seg.map.to_owner(s)])
        check.deviation = max(check.deviation, float(np.max(np.linalg.norm(ours - theirs, axis=1))) / diagonal)
    return check


# ---------------------------------------------------------------------------- counts

def occ_counts(parts: list[PartInput]) -> dict[str, int]:
    """Faces, non-degenerate edges and bodies as OCC counts them: per part, each shape
    once (TopExp.MapShapes); bodies are solids plus shells outside solids plus faces
    outside shells."""
    counts = {"faces": 0, "edges": 0, "free_edges": 0, "bodies": 0, "solids": 0}
    for part in parts:
        faces, edges, solids = (TopTools_IndexedMapOfShape() for _ in range(3))
        edge_faces = TopTools_IndexedDataMapOfShapeListOfShape()
        TopExp.MapShapesAndAncestors_s(part.shape, TopAbs_EDGE, TopAbs_FACE, edge_faces)
        TopExp.MapShapes_s(part.shape, TopAbs_FACE, faces)
        TopExp.MapShapes_s(part.shape, TopAbs_EDGE, edges)
        TopExp.MapShapes_s(part.shape, TopAbs_SOLID, solids)
        counts["faces"] += faces.Extent()
        # Edges outside every face (free wires: construction or PMI curves) are not
        # model edges of a drawing; they are counted apart.
        for i in range(1, edges.Extent() + 1):
            if BRep_Tool.Degenerated_s(TopoDS.Edge_s(edges.FindKey(i))):
                continue
            counts["edges" if edge_faces.FindFromKey(edges.FindKey(i)).Size() else "free_edges"] += 1
        counts["solids"] += solids.Extent()
        loose = 0
        for kind, owner in ((TopAbs_SHELL, TopAbs_SOLID), (TopAbs_FACE, TopAbs_SHELL)):
            owners = TopTools_IndexedDataMapOfShapeListOfShape()
            TopExp.MapShapesAndAncestors_s(part.shape, kind, owner, owners)
            loose += sum(owners.FindFromIndex(i).Size() == 0 for i in range(1, owners.Extent() + 1))
        counts["bodies"] += solids.Extent() + loose
    return counts


# ---------------------------------------------------------------------------- scene

def parts_of(source) -> list[PartInput]:
    """The placed parts `importers.load(source)` converts: a STEP / IGES / BREP path, or a
    CadQuery, build123d or OCP shape."""
    from pathlib import Path

    from illustrator.errors import InputFileError

    from . import SUFFIXES, occ_files

    if isinstance(source, (str, Path)):
        path = Path(source)
        kind = SUFFIXES.get(path.suffix.lower())
        readers = {"step": occ_files.read_step, "iges": occ_files.read_iges,
                   "brep": occ_files.read_brep}
        if kind not in readers:
            raise InputFileError(f"{path}: not an OpenCASCADE model file")
        return readers[kind](path)
    shape = occ_files.shape_of(source)
    if shape is None:
        raise InputFileError(f"cannot measure an object of type {type(source).__name__}")
    return [PartInput(shape)]


def measure_scene(parts: list[PartInput], scene: Scene, samples_per_face: int = 100,
                  rng: np.random.Generator | None = None) -> ConversionReport:
    """Measure `scene` (made by `scene_from_parts(parts)`) against the OCC shapes."""
    rng = np.random.default_rng(0) if rng is None else rng
    report = ConversionReport(diagonal=model_diagonal(parts))
    report.occ_counts = occ_counts(parts)
    report.scene_counts = {"faces": len(scene.faces), "edges": len(scene.edges),
                           "bodies": len(scene.bodies)}
    edge_index = 0
    for body in walk_bodies(parts):
        for k in range(1, body.faces.Extent() + 1):
            index = body.face_offset + k - 1
            if index >= len(scene.faces):
                return report  # the counts already tell
            shape = body.faces.FindKey(k)
            face = scene.faces[index]
            report.faces.append(measure_face(TopoDS.Face_s(shape), face, index, samples_per_face,
                                             rng, report.diagonal))
            report.loops.extend(measure_loops(shape, face, index, rng))
        for edge, ancestors in model_edges(body.shape):
            if edge_index >= len(scene.edges):
                return report
            faces = tuple(sorted({body.face_offset + body.faces.FindIndex(f) - 1 for f in ancestors
                                  if body.faces.FindIndex(f) > 0}))
            report.edges.append(measure_edge(edge, scene.edges[edge_index], edge_index, faces, rng,
                                             report.diagonal))
            edge_index += 1
    return report
