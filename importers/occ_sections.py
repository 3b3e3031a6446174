"""Body intersections: the curves where two bodies' surfaces pass through each other,
the lines a drawing of interpenetrating bodies needs beyond their edges.

For every pair of bodies whose boxes overlap, only the faces of the pairs that can cross
(occ_face_pairs.py) go into OCC's section, one section per pair of bodies (of the two
compounds of those faces: one section shares its set-up among the face pairs, which
costs more than most of them do); the pairs that only touch, most of an assembly's,
drop out before it. Section curves that lie on model edges all along (contact
outlines) are left out (occ_contact.py).
"""

from __future__ import annotations

import warnings

from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepAlgoAPI import BRepAlgoAPI_Section
from OCP.BRepBndLib import BRepBndLib
from OCP.TopAbs import TopAbs_EDGE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS

from illustrator.scene import Edge

from .occ_compound import compound
from .occ_contact import ON_EDGE_FACTOR, BodyEdges, on_model_edges
from .occ_curves import curve_segments
from .occ_face_pairs import BodyFaces, crossing_face_pairs


def body_intersections(shapes: list, faces: list[list], tolerance: float) -> list[Edge]:
    """The section curves of every pair of bodies (`shapes`, in Scene order, and each
    body's Scene faces) that are not contact outlines, each an Edge with the pair in
    `bodies`."""
    boxes = []
    for shape in shapes:
        box = Bnd_Box()
        BRepBndLib.Add_s(shape, box, False)
        boxes.append(box)
    contact = ON_EDGE_FACTOR * tolerance
    faces_of, edges_of = {}, {}

    def body_faces(k):
        if k not in faces_of:
            faces_of[k] = BodyFaces(shapes[k], faces[k], contact)
        return faces_of[k]

    def body_edges(k):
        if k not in edges_of:
            edges_of[k] = BodyEdges(shapes[k], contact)
        return edges_of[k]

    found = []
    for i in range(len(shapes)):
        for j in range(i + 1, len(shapes)):
            if boxes[i].IsOut(boxes[j]):
                continue
            a, b = body_faces(i), body_faces(j)
            pairs = crossing_face_pairs(a, b)
            if not pairs:
                continue
            faces_a = compound(a.faces[k] for k in sorted({fa for fa, _ in pairs}))
            faces_b = compound(b.faces[k] for k in sorted({fb for _, fb in pairs}))
            for edge in section_edges(faces_a, faces_b, (i, j)):
                curve = BRepAdaptor_Curve(edge)
                first, last = curve.FirstParameter(), curve.LastParameter()
                if on_model_edges(curve, first, last, [body_edges(i), body_edges(j)], tolerance):
                    continue
                segments, error = curve_segments(curve, first, last, 3, tolerance)
                found.append(Edge(segments=segments, faces=(), conversion_error=error, bodies=(i, j)))
    return found


def section_edges(shape_a, shape_b, bodies: tuple[int, int]):
    """The non-degenerate edges of OCC's section of two shapes (approximated curves)."""
    section = BRepAlgoAPI_Section(shape_a, shape_b, False)
    section.Approximation(True)
    section.SetRunParallel(True)
    # Oriented boxes drop face pairs that cannot meet where axis-aligned ones overlap
    # (faces of a rotated or diagonal part): the same curves, and 2.4-2.6 s instead of
    # 2.8-3.5 s for voronhw_Daylight_Brackets_2020's sections (166 curves).
    section.SetUseOBB(True)
    section.Build()
    if not section.IsDone():
        warnings.warn(f"OpenCASCADE could not intersect bodies {bodies[0]} and {bodies[1]}",
                      stacklevel=3)
        return []
    edges = []
    explorer = TopExp_Explorer(section.Shape(), TopAbs_EDGE)
    while explorer.More():
        edge = TopoDS.Edge_s(explorer.Current())
        explorer.Next()
        if not BRep_Tool.Degenerated_s(edge):
            edges.append(edge)
    return edges
