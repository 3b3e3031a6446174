"""OpenCASCADE curves (2D pcurves and 3D edges) as exact rational Bezier segments.

Lines, conics, Bezier and B-spline curves convert exactly: lines, parabolas and
polynomial pieces keep their parameter linearly, circles and ellipses use the half-angle
map and hyperbolas the logarithmic map of `illustrator.scene.ParameterMap`. Other curves
(offsets, anything OCC cannot name) are approximated by a B-spline in the same parameter
within a tolerance, and the reached error is returned.
"""

from __future__ import annotations

import math

import numpy as np
from OCP.GeomAbs import GeomAbs_C2, GeomAbs_CurveType

from illustrator import bernstein
from illustrator.scene import CurveSegment, MapKind, ParameterMap

# Conic pieces span at most a quarter turn: the middle weight cos(h) stays >= 0.707, so
# the rational arcs are well conditioned and their control polygons hug the curve.
MAX_ARC_SPAN = math.pi / 2

# Approximation of curves with no exact rational form: B-spline degree and span count.
APPROX_MAX_DEGREE = 8
APPROX_MAX_SEGMENTS = 200

# Parameter tolerance OCC's B-spline to Bezier splitter uses to merge knots.
KNOT_TOLERANCE = 1e-12


def _coords(p, dim: int) -> np.ndarray:
    return np.array([p.X(), p.Y(), p.Z()] if dim == 3 else [p.X(), p.Y()])


def _frame(position, dim: int):
    """Origin and the two in-plane axes of a conic's placement (gp_Ax2 or gp_Ax22d)."""
    return (_coords(position.Location(), dim), _coords(position.XDirection(), dim),
            _coords(position.YDirection(), dim))


def arc_pieces(first: float, last: float) -> list[tuple[float, float]]:
    """[first, last] cut into equal pieces of at most MAX_ARC_SPAN."""
    count = max(1, math.ceil((last - first) / MAX_ARC_SPAN - 1e-9))
    edges = np.linspace(first, last, count + 1)
    return list(zip(edges[:-1], edges[1:]))


def angular_factors(a: float, b: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Homogeneous quadratic Bernstein coefficients of (1, cos, sin) on the arc [a, b]:
    weights (1, cos h, 1) and w_k times the values at the control points."""
    m, h = 0.5 * (a + b), 0.5 * (b - a)
    one = np.array([1.0, math.cos(h), 1.0])
    cos = np.array([math.cos(a), math.cos(m), math.cos(b)])
    sin = np.array([math.sin(a), math.sin(m), math.sin(b)])
    return one, cos, sin


def conic_segments(origin, x_axis, y_axis, rx: float, ry: float, first: float,
                   last: float) -> list[CurveSegment]:
    """origin + rx cos(t) x_axis + ry sin(t) y_axis on [first, last] (circle, ellipse)."""
    segments = []
    for a, b in arc_pieces(first, last):
        one, cos, sin = angular_factors(a, b)
        xyz = one[:, None] * origin + (rx * cos)[:, None] * x_axis + (ry * sin)[:, None] * y_axis
        segments.append(CurveSegment(np.column_stack([xyz, one]),
                                     ParameterMap(a, b, MapKind.HALF_ANGLE)))
    return segments


def line_segment(origin, direction, first: float, last: float) -> CurveSegment:
    ends = np.stack([origin + first * direction, origin + last * direction])
    return CurveSegment(np.column_stack([ends, np.ones(2)]), ParameterMap(first, last))


def parabola_segment(origin, x_axis, y_axis, focal: float, first: float,
                     last: float) -> CurveSegment:
    """origin + t^2/(4 f) x_axis + t y_axis: a quadratic; its Bernstein coefficients on
    [first, last] are P(first), P(first) + (last - first)/2 P'(first), P(last)."""
    def value(t):
        return origin + (t * t / (4 * focal)) * x_axis + t * y_axis

    slope = (first / (2 * focal)) * x_axis + y_axis
    xyz = np.stack([value(first), value(first) + 0.5 * (last - first) * slope, value(last)])
    return CurveSegment(np.column_stack([xyz, np.ones(3)]), ParameterMap(first, last))


def hyperbola_segment(origin, x_axis, y_axis, a: float, b: float, first: float,
                      last: float) -> CurveSegment:
    """origin + a cosh(t) x_axis + b sinh(t) y_axis. With u = e^t, w = u:
    w P = u origin + (a/2)(u^2 + 1) x_axis + (b/2)(u^2 - 1) y_axis, quadratic in u;
    its Bernstein coefficients on [u0, u1] are f(u0), f(u0) + (u1 - u0)/2 f'(u0), f(u1)."""
    u0, u1 = math.exp(first), math.exp(last)

    def value(u):
        return u * origin + 0.5 * a * (u * u + 1) * x_axis + 0.5 * b * (u * u - 1) * y_axis

    slope = origin + a * u0 * x_axis + b * u0 * y_axis
    xyz = np.stack([value(u0), value(u0) + 0.5 * (u1 - u0) * slope, value(u1)])
    w = np.array([u0, 0.5 * (u0 + u1), u1])
    return CurveSegment(np.column_stack([xyz, w]), ParameterMap(first, last, MapKind.LOGARITHMIC))


def bezier_control_points(curve, dim: int) -> np.ndarray:
    """Homogeneous (k, dim + 1) control points of a Geom_BezierCurve / Geom2d_BezierCurve."""
    k = curve.NbPoles()
    out = np.empty((k, dim + 1))
    for i in range(k):
        w = curve.Weight(i + 1)
        out[i, :dim] = w * _coords(curve.Pole(i + 1), dim)
        out[i, dim] = w
    return out


def restrict_segment(points: np.ndarray, a: float, b: float) -> np.ndarray:
    """Homogeneous control points of the piece on [a, b] of a Bezier segment on [0, 1]."""
    if a == 0.0 and b == 1.0:
        return points
    return np.column_stack([bernstein.restrict(points[:, j], a, b) for j in range(points.shape[1])])


# Overshoot of a parameter range past a periodic domain's ends that counts as rounding,
# relative to the period.
PERIODIC_OVERSHOOT = 1e-9


def clamp_to_domain(lo: float, hi: float, first: float, last: float, periodic: bool):
    """[lo, hi] clamped to [first, last]; a periodic range only where it overshoots by
    rounding (a genuinely shifted period is left for OCC to handle)."""
    if not periodic:
        return max(lo, first), min(hi, last)
    slack = PERIODIC_OVERSHOOT * (last - first)
    if first - slack <= lo < first:
        lo = first
    if last < hi <= last + slack:
        hi = last
    return lo, hi


def bspline_segments(curve, first: float, last: float, dim: int) -> list[CurveSegment]:
    """Bezier pieces of a B-spline between first and last: knot insertion (OCC)."""
    if dim == 3:
        from OCP.GeomConvert import GeomConvert_BSplineCurveToBezierCurve as Splitter
    else:
        from OCP.Geom2dConvert import Geom2dConvert_BSplineCurveToBezierCurve as Splitter
    from OCP.TColStd import TColStd_Array1OfReal

    # An edge's range may overshoot the curve's domain (or period) by rounding.
    first, last = clamp_to_domain(first, last, curve.FirstParameter(), curve.LastParameter(),
                                  curve.IsPeriodic())
    splitter = Splitter(curve, first, last, KNOT_TOLERANCE)
    count = splitter.NbArcs()
    knots = TColStd_Array1OfReal(1, count + 1)
    splitter.Knots(knots)
    return [CurveSegment(bezier_control_points(splitter.Arc(i + 1), dim),
                         ParameterMap(knots.Value(i + 1), knots.Value(i + 2)))
            for i in range(count)]


def curve_segments(adaptor, first: float, last: float, dim: int,
                   tolerance: float) -> tuple[list[CurveSegment], float]:
    """Rational Bezier segments of `adaptor` (an OCC curve adaptor placed in model
    coordinates: BRepAdaptor_Curve, BRepAdaptor_Curve2d, or a Geom(2d)Adaptor_Curve) on
    [first, last], in order, and the conversion error (0.0 when exact).

    `tolerance` bounds the approximation of curves that have no exact form.
    """
    kind = adaptor.GetType()
    if kind == GeomAbs_CurveType.GeomAbs_Line:
        line = adaptor.Line()
        return [line_segment(_coords(line.Location(), dim), _coords(line.Direction(), dim),
                             first, last)], 0.0
    if kind == GeomAbs_CurveType.GeomAbs_Circle:
        circle = adaptor.Circle()
        o, x, y = _frame(circle.Position() if dim == 3 else circle.Axis(), dim)
        r = circle.Radius()
        return conic_segments(o, x, y, r, r, first, last), 0.0
    if kind == GeomAbs_CurveType.GeomAbs_Ellipse:
        ellipse = adaptor.Ellipse()
        o, x, y = _frame(ellipse.Position() if dim == 3 else ellipse.Axis(), dim)
        return conic_segments(o, x, y, ellipse.MajorRadius(), ellipse.MinorRadius(), first,
                              last), 0.0
    if kind == GeomAbs_CurveType.GeomAbs_Parabola:
        parabola = adaptor.Parabola()
        o, x, y = _frame(parabola.Position() if dim == 3 else parabola.Axis(), dim)
        return [parabola_segment(o, x, y, parabola.Focal(), first, last)], 0.0
    if kind == GeomAbs_CurveType.GeomAbs_Hyperbola:
        hyperbola = adaptor.Hyperbola()
        o, x, y = _frame(hyperbola.Position() if dim == 3 else hyperbola.Axis(), dim)
        return [hyperbola_segment(o, x, y, hyperbola.MajorRadius(), hyperbola.MinorRadius(),
                                  first, last)], 0.0
    if kind == GeomAbs_CurveType.GeomAbs_BezierCurve:
        points = bezier_control_points(adaptor.Bezier(), dim)
        return [CurveSegment(restrict_segment(points, first, last),
                             ParameterMap(first, last))], 0.0
    if kind == GeomAbs_CurveType.GeomAbs_BSplineCurve:
        return bspline_segments(adaptor.BSpline(), first, last, dim), 0.0
    return approximate_curve(adaptor, dim, tolerance)


def approximate_curve(adaptor, dim: int, tolerance: float) -> tuple[list[CurveSegment], float]:
    """A B-spline in the same parameter within `tolerance` (offset and other curves).
    `adaptor` is already bounded to the piece wanted (BRepAdaptor_Curve / _Curve2d)."""
    if dim == 3:
        from OCP.GeomConvert import GeomConvert_ApproxCurve as Approx
    else:
        from OCP.Geom2dConvert import Geom2dConvert_ApproxCurve as Approx
    approx = Approx(adaptor, tolerance, GeomAbs_C2, APPROX_MAX_SEGMENTS, APPROX_MAX_DEGREE)
    if not approx.HasResult():
        raise ValueError("OpenCASCADE found no approximation of a curve")
    curve = approx.Curve()
    segments = bspline_segments(curve, curve.FirstParameter(), curve.LastParameter(), dim)
    return segments, float(approx.MaxError())
