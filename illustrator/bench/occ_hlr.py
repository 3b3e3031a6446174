"""OpenCASCADE's exact hidden-line removal (`HLRBRep_Algo`, the algorithm CadQuery's SVG
export calls) in exactly one of our views, its lines sampled as polylines in our drawing
coordinates.

The projector's frame is gp_Ax2(origin, N, Vx) with N = -view.direction (toward the eye)
and Vx = view.right; OCC then draws a point P at ((P - origin).Vx, (P - origin).(N x Vx))
in the plane z = 0, and N x Vx = view.up: OCC's projected (x, y) are our drawing's (x, y)
(tests/test_bench_draw.py checks this on a box).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from illustrator.view import View

# Our line sets, and the HLRBRep_HLRToShape compounds that hold OCC's lines of each:
# sharp edges and outlines (OCC's name for silhouettes), and the smooth (G1, "Rg1")
# edges that are compared only as what a line of the other drawing may lie on.
LINE_SETS: dict[str, tuple[str, ...]] = {
    "visible": ("VCompound", "OutLineVCompound"),
    "hidden": ("HCompound", "OutLineHCompound"),
    "visible smooth": ("Rg1LineVCompound",),
    "hidden smooth": ("Rg1LineHCompound",),
}

# Tolerance handed to BRepLib.BuildCurves3d for the projected edges (as CadQuery does:
# edges made from 2D curves alone can crash the adaptors).
BUILD_CURVES_TOLERANCE = 1e-5


@dataclass
class OccLines:
    """OCC's drawing: polylines (n, 2) per line set, and the time of Update + Hide."""

    lines: dict[str, list[np.ndarray]]
    seconds: float


def projector(view: View):
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt
    from OCP.HLRAlgo import HLRAlgo_Projector

    frame = gp_Ax2(gp_Pnt(*map(float, view.origin)), gp_Dir(*map(float, -view.direction)),
                   gp_Dir(*map(float, view.right)))
    return HLRAlgo_Projector(frame)


def edge_polyline(edge, deflection: float) -> np.ndarray:
    """Points of a projected edge within `deflection` of it (GCPnts_QuasiUniformDeflection)."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.GCPnts import GCPnts_QuasiUniformDeflection

    curve = BRepAdaptor_Curve(edge)
    points = GCPnts_QuasiUniformDeflection(curve, deflection)
    if not points.IsDone() or points.NbPoints() == 0:
        return np.zeros((0, 2))
    return np.array([(p.X(), p.Y()) for p in (points.Value(i) for i in range(1, points.NbPoints() + 1))])


def compound_polylines(compound, deflection: float) -> list[np.ndarray]:
    from OCP.BRepLib import BRepLib
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    if compound.IsNull():
        return []
    BRepLib.BuildCurves3d_s(compound, BUILD_CURVES_TOLERANCE)
    out = []
    explorer = TopExp_Explorer(compound, TopAbs_EDGE)
    while explorer.More():
        polyline = edge_polyline(TopoDS.Edge_s(explorer.Current()), deflection)
        if len(polyline):
            out.append(polyline)
        explorer.Next()
    return out


def occ_hidden_lines(shape, view: View, deflection: float) -> OccLines:
    """HLRBRep_Algo on `shape` (a TopoDS_Shape) seen in `view`; edges sampled within
    `deflection` (model units)."""
    from OCP.HLRBRep import HLRBRep_Algo, HLRBRep_HLRToShape

    algo = HLRBRep_Algo()
    algo.Add(shape)
    algo.Projector(projector(view))
    start = time.perf_counter()
    algo.Update()
    algo.Hide()
    seconds = time.perf_counter() - start
    shapes = HLRBRep_HLRToShape(algo)
    lines = {name: [p for getter in getters
                    for p in compound_polylines(getattr(shapes, getter)(), deflection)]
             for name, getters in LINE_SETS.items()}
    return OccLines(lines, seconds)
