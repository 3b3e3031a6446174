"""OpenCASCADE's 2D curve/curve intersector as an independent oracle for ``intersect_curves``.

Our control points become a ``Geom2d_BezierCurve`` (Cartesian poles w x / w, w y / w
with weights w for a rational curve; OCC's Bezier parameter runs over [0, 1] like ours)
and ``Geom2dInt_GInter`` intersects them. That is the intersector
``Geom2dAPI_InterCurveCurve(C1, C2, tol)`` runs with both tolerances equal to ``tol``;
we call it directly because in OCP 7.9 ``Geom2dAPI_InterCurveCurve.Intersector()``
raises ``StdFail_NotDone`` instead of handing back the parameters.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from OCP.Geom2d import Geom2d_BezierCurve
from OCP.Geom2dAdaptor import Geom2dAdaptor_Curve
from OCP.Geom2dInt import Geom2dInt_GInter
from OCP.gp import gp_Pnt2d
from OCP.IntRes2d import IntRes2d_TypeTrans
from OCP.TColgp import TColgp_Array1OfPnt2d
from OCP.TColStd import TColStd_Array1OfReal

from ..curves import as_homogeneous

# OCC's confusion and intersection tolerance (model distance): the tightest value at
# which its results stay complete on our random pairs (see tests/test_curves_vs_occ.py).
OCC_TOLERANCE = 1e-12


@dataclass(frozen=True)
class OccIntersections:
    """OCC's answer in the shape of ``illustrator.CurveIntersections``."""

    s: np.ndarray
    t: np.ndarray
    tangent: np.ndarray
    overlaps: np.ndarray  # (k, 2, 2) as [[s0, s1], [t0, t1]]
    seconds: float        # wall time of the intersector alone

    def __len__(self) -> int:
        return len(self.s)


def occ_bezier(points) -> Geom2d_BezierCurve:
    """Control points (k, 2) or homogeneous (k, 3) as an OCC Bezier curve."""
    h = as_homogeneous(points)
    weights = h[:, 2]
    poles = TColgp_Array1OfPnt2d(1, len(h))
    for i, (wx, wy, w) in enumerate(h, start=1):
        poles.SetValue(i, gp_Pnt2d(wx / w, wy / w))
    if np.all(weights == 1.0):
        return Geom2d_BezierCurve(poles)
    occ_weights = TColStd_Array1OfReal(1, len(h))
    for i, w in enumerate(weights, start=1):
        occ_weights.SetValue(i, float(w))
    return Geom2d_BezierCurve(poles, occ_weights)


def occ_intersect_curves(P, Q, tol: float = OCC_TOLERANCE) -> OccIntersections:
    """All intersections OCC finds between the Bezier curves P and Q."""
    return occ_intersect_bezier(occ_bezier(P), occ_bezier(Q), tol)


def occ_intersect_bezier(P: Geom2d_BezierCurve, Q: Geom2d_BezierCurve,
                         tol: float = OCC_TOLERANCE) -> OccIntersections:
    """Like ``occ_intersect_curves`` for curves already converted (what the bench times)."""
    start = time.perf_counter()
    inter = Geom2dInt_GInter(Geom2dAdaptor_Curve(P), Geom2dAdaptor_Curve(Q), tol, tol)
    seconds = time.perf_counter() - start
    if not inter.IsDone():
        raise RuntimeError("OCC Geom2dInt_GInter did not finish")
    points = [inter.Point(i) for i in range(1, inter.NbPoints() + 1)]
    points.sort(key=lambda p: p.ParamOnFirst())
    s = np.array([p.ParamOnFirst() for p in points], dtype=np.float64)
    t = np.array([p.ParamOnSecond() for p in points], dtype=np.float64)
    touch = IntRes2d_TypeTrans.IntRes2d_Touch
    tangent = np.array([p.TransitionOfFirst().TransitionType() == touch for p in points],
                       dtype=bool)
    overlaps = []
    for i in range(1, inter.NbSegments() + 1):
        seg = inter.Segment(i)
        if not (seg.HasFirstPoint() and seg.HasLastPoint()):
            raise RuntimeError("OCC returned an unbounded overlap between Bezier curves")
        first, last = seg.FirstPoint(), seg.LastPoint()
        overlaps.append([[first.ParamOnFirst(), last.ParamOnFirst()],
                         [first.ParamOnSecond(), last.ParamOnSecond()]])
    return OccIntersections(s=s, t=t, tangent=tangent,
                            overlaps=np.array(overlaps, dtype=np.float64).reshape(-1, 2, 2),
                            seconds=seconds)
