"""Contact outlines: section curves of two bodies that lie on model edges.

Where bodies merely touch (a bolt head on a plate, a part resting on another), OCC's
section of the pair returns the outline of the contact, which runs along model edges of
one body or the other. Those curves draw nothing the edges do not, and in the drawing
they are the worst case for the curve kernel: two lines within the approximation
tolerance of each other over their whole length cost O(1/sqrt(d)) clipping steps per
pair (curve_intersect.hpp). They are recognised here, once per scene, by samples.
"""

from __future__ import annotations

from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Tool
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.TopAbs import TopAbs_EDGE
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS
from OCP.TopTools import TopTools_IndexedMapOfShape

# Interior samples of a section curve that must all lie on model edges.
SECTION_SAMPLES = 8

# A sample lies on an edge within this many times the section's approximation tolerance
# (plus the edge's own tolerance): the section is approximated to that tolerance, and
# OCC intersects within the faces' tolerances.
ON_EDGE_FACTOR = 10.0


class BodyEdges:
    """One body's edges with their boxes, for point-on-edge queries."""

    def __init__(self, shape, margin: float):
        edges = TopTools_IndexedMapOfShape()
        TopExp.MapShapes_s(shape, TopAbs_EDGE, edges)
        self.edges = []
        for k in range(1, edges.Extent() + 1):
            edge = TopoDS.Edge_s(edges.FindKey(k))
            if BRep_Tool.Degenerated_s(edge):
                continue
            box = Bnd_Box()
            BRepBndLib.Add_s(edge, box, False)
            box.Enlarge(margin + BRep_Tool.Tolerance_s(edge))
            self.edges.append((edge, box, BRep_Tool.Tolerance_s(edge)))

    def near(self, point, distance: float) -> bool:
        """Is the point within `distance` (plus the edge's tolerance) of one of the edges?"""
        vertex = None
        for edge, box, own in self.edges:
            if box.IsOut(point):
                continue
            vertex = vertex or BRepBuilderAPI_MakeVertex(point).Vertex()
            found = BRepExtrema_DistShapeShape(vertex, edge)
            if found.IsDone() and found.Value() <= distance + own:
                return True
        return False


def on_model_edges(curve, first: float, last: float, bodies: list[BodyEdges], tolerance: float) -> bool:
    """Does the section curve (an adaptor on [first, last]) lie on edges of the bodies
    at all its samples?"""
    distance = ON_EDGE_FACTOR * tolerance
    for k in range(SECTION_SAMPLES):
        point = curve.Value(first + (last - first) * (k + 0.5) / SECTION_SAMPLES)
        if not any(body.near(point, distance) for body in bodies):
            return False
    return True
