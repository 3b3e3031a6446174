"""An independent visibility oracle for drawing tests: rays through OpenCASCADE.

`OccRays(shape)` loads the shape once into `IntCurvesFace_ShapeIntersector`;
`nearest_hits(points, toward_eye)` gives, for each point, the distance along the ray
toward the eye to the nearest face hit beyond `t_min` (inf if none). Nothing here uses
our kernel or our Scene.

Also helpers to sample OCC model edges (seams and degenerate edges left out, as drawings
leave them out) and the section curves where solids pass through each other.
"""

from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepAlgoAPI import BRepAlgoAPI_Section
from OCP.BRepBndLib import BRepBndLib
from OCP.Bnd import Bnd_Box
from OCP.gp import gp_Dir, gp_Lin, gp_Pnt
from OCP.IntCurvesFace import IntCurvesFace_ShapeIntersector
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_SOLID
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopoDS import TopoDS
from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape, TopTools_IndexedMapOfShape

from importers.occ_compound import compound  # noqa: F401 (the tests take it from here)

# Tolerance handed to the intersector (model units).
INTERSECTOR_TOLERANCE = 1e-7


def occ(shape):
    """The TopoDS_Shape of a CadQuery / build123d shape (or the shape itself)."""
    return getattr(shape, "wrapped", shape)


def diagonal(shape) -> float:
    box = Bnd_Box()
    BRepBndLib.Add_s(occ(shape), box)
    x0, y0, z0, x1, y1, z1 = box.Get()
    return float(np.linalg.norm([x1 - x0, y1 - y0, z1 - z0]))


class OccRays:
    def __init__(self, shape):
        self.shape = occ(shape)
        self.intersector = IntCurvesFace_ShapeIntersector()
        self.intersector.Load(self.shape, INTERSECTOR_TOLERANCE)

    def nearest_hits(self, points, toward_eye, t_min: float) -> np.ndarray:
        """Distance to the nearest hit beyond t_min along P + t toward_eye (inf: none)."""
        d = np.asarray(toward_eye, dtype=float)
        d = d / np.linalg.norm(d)
        direction = gp_Dir(*d)
        out = np.full(len(points), np.inf)
        for k, p in enumerate(np.asarray(points, dtype=float)):
            self.intersector.Perform(gp_Lin(gp_Pnt(*p), direction), t_min, 1e300)
            if not self.intersector.IsDone():
                continue
            n = self.intersector.NbPnt()
            if n:
                out[k] = min(self.intersector.WParameter(i) for i in range(1, n + 1))
        return out


def solids_of(shape) -> list:
    out = []
    ex = TopExp_Explorer(occ(shape), TopAbs_SOLID)
    while ex.More():
        out.append(ex.Current())
        ex.Next()
    return out


def edge_curves(shape):
    """(edge, adaptor) of each drawn model edge: no degenerate edges, no seams (an edge
    closed on one of its faces), each edge once."""
    shape = occ(shape)
    edges = TopTools_IndexedMapOfShape()
    TopExp.MapShapes_s(shape, TopAbs_EDGE, edges)
    faces_of = TopTools_IndexedDataMapOfShapeListOfShape()
    TopExp.MapShapesAndAncestors_s(shape, TopAbs_EDGE, TopAbs_FACE, faces_of)
    out = []
    for i in range(1, edges.Extent() + 1):
        edge = TopoDS.Edge_s(edges.FindKey(i))
        if BRep_Tool.Degenerated_s(edge):
            continue
        faces = faces_of.FindFromKey(edge)
        if any(BRep_Tool.IsClosed_s(edge, TopoDS.Face_s(f)) for f in faces):
            continue
        out.append((edge, BRepAdaptor_Curve(edge)))
    return out


def sample_curve(adaptor, spacing: float, minimum: int = 8) -> np.ndarray:
    """Points along an edge, about `spacing` apart (ends included)."""
    a, b = adaptor.FirstParameter(), adaptor.LastParameter()
    coarse = np.linspace(a, b, 65)
    pts = np.array([_xyz(adaptor.Value(float(t))) for t in coarse])
    length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
    n = max(minimum, int(np.ceil(length / spacing)) + 1)
    return np.array([_xyz(adaptor.Value(float(t))) for t in np.linspace(a, b, n)])


def section_curves(solids) -> list:
    """Adaptors of the section edges between every pair of solids."""
    out = []
    for i in range(len(solids)):
        for j in range(i + 1, len(solids)):
            sec = BRepAlgoAPI_Section(solids[i], solids[j])
            sec.Build()
            ex = TopExp_Explorer(sec.Shape(), TopAbs_EDGE)
            while ex.More():
                out.append(BRepAdaptor_Curve(TopoDS.Edge_s(ex.Current())))
                ex.Next()
    return out


def _xyz(p) -> np.ndarray:
    return np.array([p.X(), p.Y(), p.Z()])
