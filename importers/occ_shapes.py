"""OpenCASCADE shapes (TopoDS) to the Scene: faces with patches and trims, model edges
with their faces and smoothness, one body per solid."""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d, BRepAdaptor_Surface
from OCP.BRepLib import BRepLib
from OCP.BRepTools import BRepTools, BRepTools_WireExplorer
from OCP.GeomAbs import GeomAbs_C0
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_REVERSED, TopAbs_SHELL, TopAbs_SOLID, TopAbs_WIRE
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Shape
from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape, TopTools_IndexedMapOfShape

from illustrator.scene import Body, CurveSegment, Edge, Face, ParameterMap, Scene, TrimLoop

from .occ_curves import CurvePieces, curve_pieces, curve_segments
from .occ_sections import body_intersections
from .occ_surfaces import surface_patches, surface_quadric

# Faces meeting at an edge with normals closer than this angle (radians) count as smooth
# (G1): below what a drawing shows as a crease, above the G1 gaps of exported fillets.
SMOOTH_ANGLE = 1e-3

# Approximations (only for geometry with no exact rational form) aim at this fraction of
# the model's bounding-box diagonal.
RELATIVE_APPROXIMATION_TOLERANCE = 1e-7

# Samples per segment for the signed area that orients trim loops; the sign of the area
# is all that is needed, and the loops are simple curves.
AREA_SAMPLES = 16


@dataclass(frozen=True)
class PartInput:
    """A placed shape from a file or from memory, with what the source says of it."""

    shape: TopoDS_Shape
    name: str | None = None
    color: tuple[float, float, float] | None = None


def reversed_segment(segment: CurveSegment) -> CurveSegment:
    m = segment.map
    return CurveSegment(segment.control_points[::-1].copy(), ParameterMap(m.hi, m.lo, m.kind))


@functools.lru_cache(maxsize=None)
def _area_basis(degree: int) -> np.ndarray:
    """Bernstein basis of one degree at AREA_SAMPLES parameters in [0, 1)."""
    s = np.linspace(0.0, 1.0, AREA_SAMPLES, endpoint=False)[:, None]
    k = np.arange(degree + 1)[None, :]
    return np.array([math.comb(degree, i) for i in range(degree + 1)]) * s**k * (1 - s) ** (degree - k)


def loop_samples(pieces: list[CurvePieces]) -> np.ndarray:
    """(m, 2) points along a loop given as curves' pieces, AREA_SAMPLES per piece."""
    pts = []
    for p in pieces:
        h = _area_basis(p.control_points.shape[1] - 1) @ p.control_points
        pts.append((h[..., :2] / h[..., 2:]).reshape(-1, 2))
    return np.concatenate(pts)


def signed_area(samples: np.ndarray) -> float:
    """Shoelace area of a closed polygon (positive: counter-clockwise)."""
    q = np.concatenate([samples[1:], samples[:1]])
    return 0.5 * float(np.sum(samples[:, 0] * q[:, 1] - q[:, 0] * samples[:, 1]))


def face_loops(face, tolerance: float) -> tuple[list[TrimLoop], float]:
    """The face's wires as parameter-space loops, outer counter-clockwise, holes clockwise."""
    outer = BRepTools.OuterWire_s(face)
    wires, error = [], 0.0
    explorer = TopExp_Explorer(face, TopAbs_WIRE)
    while explorer.More():
        wire = TopoDS.Wire_s(explorer.Current())
        curves: list[CurvePieces] = []
        edges = BRepTools_WireExplorer(wire, face)
        while edges.More():
            edge = edges.Current()
            curve = BRepAdaptor_Curve2d(edge, face)
            pieces, err = curve_pieces(curve, curve.FirstParameter(), curve.LastParameter(), 2,
                                       tolerance)
            error = max(error, err)
            curves.append(pieces.reversed() if edge.Orientation() == TopAbs_REVERSED else pieces)
            edges.Next()
        if curves:
            wires.append((curves, wire.IsSame(outer)))
        explorer.Next()
    # OCC orients wires by the face's orientation; we want one convention in (u, v).
    outer_area = sum(signed_area(loop_samples(curves)) for curves, is_outer in wires if is_outer)
    if outer_area < 0:
        wires = [([c.reversed() for c in reversed(curves)], is_outer) for curves, is_outer in wires]
    loops = [TrimLoop([s for c in curves for s in c.segments()], is_outer) for curves, is_outer in wires]
    loops.sort(key=lambda l: not l.is_outer)
    return loops, error


def convert_face(face, body: int, tolerance: float, name: str | None,
                 color: tuple[float, float, float] | None) -> Face:
    # Restricted to the face, the adaptor holds BRepTools.UVBounds of it: not computed twice.
    adaptor = BRepAdaptor_Surface(face, True)
    u0, u1 = adaptor.FirstUParameter(), adaptor.LastUParameter()
    v0, v1 = adaptor.FirstVParameter(), adaptor.LastVParameter()
    kind, patches, error = surface_patches(adaptor, u0, u1, v0, v1, tolerance)
    loops, trim_error = face_loops(face, tolerance)
    return Face(patches=patches, loops=loops, surface_type=kind, body=body,
                reversed=face.Orientation() == TopAbs_REVERSED, name=name, color=color,
                conversion_error=max(error, trim_error), tolerance=face_tolerance(face),
                quadric=surface_quadric(adaptor))


def face_tolerance(face) -> float:
    """The largest tolerance OCC records on the face and its edges: how far apart the
    source lets the face's trims and its neighbours' be."""
    return float(max(BRep_Tool.Tolerance_s(face), BRep_Tool.MaxTolerance_s(face, TopAbs_EDGE)))


def body_shapes(shape) -> list[TopoDS_Shape]:
    """One shape per solid, then one for each shell or face outside any solid."""
    found = []
    explorer = TopExp_Explorer(shape, TopAbs_SOLID)
    while explorer.More():
        found.append(explorer.Current())
        explorer.Next()
    explorer = TopExp_Explorer(shape, TopAbs_SHELL, TopAbs_SOLID)
    while explorer.More():
        found.append(explorer.Current())
        explorer.Next()
    explorer = TopExp_Explorer(shape, TopAbs_FACE, TopAbs_SHELL)
    while explorer.More():
        found.append(explorer.Current())
        explorer.Next()
    return found


@dataclass(frozen=True)
class BodyShapes:
    """One body of the Scene as OCC sees it: its shape, its faces in Scene order
    (TopExp.MapShapes), and the Scene index of its first face."""

    part: PartInput
    index: int
    shape: TopoDS_Shape
    faces: TopTools_IndexedMapOfShape
    face_offset: int


def walk_bodies(parts: list[PartInput]):
    """The bodies of `parts` in Scene order (BodyShapes). `scene_from_parts` and
    `occ_check` both walk this iterator, so face and body indices agree by construction."""
    index = offset = 0
    for part in parts:
        for shape in body_shapes(part.shape):
            faces = TopTools_IndexedMapOfShape()
            TopExp.MapShapes_s(shape, TopAbs_FACE, faces)
            yield BodyShapes(part, index, shape, faces, offset)
            index += 1
            offset += faces.Extent()


def model_diagonal(parts: list[PartInput]) -> float:
    """The bounding-box diagonal of all parts (OCC's Bnd_Box), 1.0 for an empty box: the
    length that relative tolerances refer to."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    box = Bnd_Box()
    for part in parts:
        BRepBndLib.Add_s(part.shape, box)
    return float(np.sqrt(box.SquareExtent())) if not box.IsVoid() else 1.0


def shapes_in(shapes) -> list:
    """The members of a TopTools_ListOfShape. Python iteration over OCP lists costs about
    0.3 ms per list; an edge's list of faces nearly always has one or two members, which
    First() and Last() give at once."""
    n = shapes.Size()
    if n == 0:
        return []
    if n <= 2:
        return [shapes.First(), shapes.Last()][:n]
    return list(shapes)


def model_edges(shape):
    """(edge, faces of `shape` it bounds) for every non-degenerate edge of `shape`, in
    the order of the Scene's edges (TopExp.MapShapesAndAncestors). `occ_check` walks the
    same iterator, so the Scene and its measurement cannot drift apart."""
    ancestors = TopTools_IndexedDataMapOfShapeListOfShape()
    TopExp.MapShapesAndAncestors_s(shape, TopAbs_EDGE, TopAbs_FACE, ancestors)
    for i in range(1, ancestors.Extent() + 1):
        edge = TopoDS.Edge_s(ancestors.FindKey(i))
        if BRep_Tool.Degenerated_s(edge):
            continue
        yield edge, shapes_in(ancestors.FindFromIndex(i))


def convert_edges(shape, face_index: TopTools_IndexedMapOfShape, face_offset: int,
                  tolerance: float) -> list[Edge]:
    """Every non-degenerate edge of one body with the faces it bounds."""
    BRepLib.EncodeRegularity_s(shape, SMOOTH_ANGLE)
    edges = []
    for edge, ancestors in model_edges(shape):
        faces, bounded = [], []
        for f in ancestors:
            k = face_index.FindIndex(f)
            if k > 0 and face_offset + k - 1 not in faces:
                faces.append(face_offset + k - 1)
                bounded.append(TopoDS.Face_s(f))
        curve = BRepAdaptor_Curve(edge)
        segments, error = curve_segments(curve, curve.FirstParameter(), curve.LastParameter(), 3,
                                         tolerance)
        seam = len(faces) == 1 and BRep_Tool.IsClosed_s(edge, bounded[0])
        smooth = seam or (len(faces) == 2 and BRep_Tool.Continuity_s(edge, *bounded) != GeomAbs_C0)
        edges.append(Edge(segments=segments, faces=tuple(faces), smooth=smooth, seam=seam,
                          conversion_error=error))
    return edges


def scene_from_parts(parts: list[PartInput], source: str | None = None,
                     intersections: bool = False) -> Scene:
    """Convert placed parts to a Scene. Faces whose geometry had to be approximated are
    named in one warning. With `intersections`, the curves where bodies pass through
    each other are computed too (Scene.intersections, occ_sections.py): drawings need
    them."""
    diagonal = model_diagonal(parts)
    tolerance = RELATIVE_APPROXIMATION_TOLERANCE * max(diagonal, 1e-300)

    scene = Scene(source=source)
    approximated = []
    bodies = []
    for body in walk_bodies(parts):
        bodies.append(body)
        scene.bodies.append(Body(body.part.name, body.part.color))
        for k in range(1, body.faces.Extent() + 1):
            face = TopoDS.Face_s(body.faces.FindKey(k))
            converted = convert_face(face, body.index, tolerance, None, body.part.color)
            if converted.conversion_error > 0:
                approximated.append(f"face {len(scene.faces)} ({converted.surface_type}, "
                                    f"error {converted.conversion_error:.2g} of "
                                    f"{diagonal:.3g})")
            scene.faces.append(converted)
        scene.edges.extend(convert_edges(body.shape, body.faces, body.face_offset, tolerance))
    if approximated:
        warnings.warn("approximated geometry with no exact rational form: " + ", ".join(approximated),
                      stacklevel=2)
    if intersections:
        scene.intersections = body_intersections(
            [b.shape for b in bodies],
            [scene.faces[b.face_offset:b.face_offset + b.faces.Extent()] for b in bodies], tolerance)
    return scene

