"""OpenCASCADE curves (2D pcurves and 3D edges) as exact rational Bezier segments.

Lines, conics, Bezier and B-spline curves convert exactly: lines, parabolas and
polynomial pieces keep their parameter linearly, circles and ellipses use the half-angle
map and hyperbolas the logarithmic map of `illustrator.scene.ParameterMap`. Other curves
(offsets, anything OCC cannot name) are approximated by a B-spline in the same parameter
within a tolerance, and the reached error is returned.
"""

from __future__ import annotations

import math
from itertools import chain
from typing import NamedTuple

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

# Consecutive weights of a Bezier arc that differ by no more than this make it
# polynomial for OCC (gp::Resolution, Geom(2d)_BezierCurve's rationality test): its
# weights then read 1, and so must ours for the same control points.
WEIGHT_RESOLUTION = np.finfo(np.float64).tiny


class CurvePieces(NamedTuple):
    """Consecutive rational Bezier pieces of one curve, all of one degree: homogeneous
    control points (n, k, d + 1), piece i covering [lo[i], hi[i]] of the curve's
    parameter by `kind`. One array per curve instead of one per piece: a trim loop is
    reversed, sampled and cut into CurveSegments a curve at a time."""

    control_points: np.ndarray
    lo: list[float]
    hi: list[float]
    kind: MapKind = MapKind.LINEAR

    def segments(self) -> list[CurveSegment]:
        return [CurveSegment(points, ParameterMap(lo, hi, self.kind))
                for points, lo, hi in zip(self.control_points, self.lo, self.hi)]

    def reversed(self) -> CurvePieces:
        """The same pieces run backwards: last piece first, each from its end."""
        return CurvePieces(self.control_points[::-1, ::-1].copy(), self.hi[::-1], self.lo[::-1],
                           self.kind)


def _frame(position):
    """Origin and the two in-plane axes of a conic's placement (gp_Ax2 or gp_Ax22d)."""
    return position.Location().Coord(), position.XDirection().Coord(), position.YDirection().Coord()


def arc_ends(first: float, last: float) -> list[float]:
    """The ends of [first, last] cut into equal pieces of at most MAX_ARC_SPAN (placed
    as np.linspace places them)."""
    count = max(1, math.ceil((last - first) / MAX_ARC_SPAN - 1e-9))
    step = (last - first) / count
    return [first + i * step for i in range(count)] + [last]


def angular_factors(ends: list[float]) -> tuple[list, list, list]:
    """Homogeneous quadratic Bernstein coefficients of (1, cos, sin) on each arc
    [ends[i], ends[i + 1]], a triple per arc: weights (1, cos h, 1) and w_k times the
    values at the control points. Plain floats: a conic has one to four arcs, too few
    for numpy's per-call cost to pay."""
    one, cos, sin = [], [], []
    for a, b in zip(ends[:-1], ends[1:]):
        m, h = 0.5 * (a + b), 0.5 * (b - a)
        one.append((1.0, math.cos(h), 1.0))
        cos.append((math.cos(a), math.cos(m), math.cos(b)))
        sin.append((math.sin(a), math.sin(m), math.sin(b)))
    return one, cos, sin


def conic_pieces(origin, x_axis, y_axis, rx: float, ry: float, first: float,
                 last: float) -> CurvePieces:
    """origin + rx cos(t) x_axis + ry sin(t) y_axis on [first, last] (circle, ellipse).
    The coordinates are spelt out for the plane and for space: this runs for every
    circular edge and trim, where generic per-coordinate loops cost twice as much."""
    ends = arc_ends(first, last)
    flat = []
    for weights, cos, sin in zip(*angular_factors(ends)):
        for w, c, s in zip(weights, cos, sin):
            c, s = rx * c, ry * s
            if len(origin) == 3:
                flat += (w * origin[0] + c * x_axis[0] + s * y_axis[0],
                         w * origin[1] + c * x_axis[1] + s * y_axis[1],
                         w * origin[2] + c * x_axis[2] + s * y_axis[2], w)
            else:
                flat += (w * origin[0] + c * x_axis[0] + s * y_axis[0],
                         w * origin[1] + c * x_axis[1] + s * y_axis[1], w)
    points = np.array(flat).reshape(len(ends) - 1, 3, len(origin) + 1)
    return CurvePieces(points, ends[:-1], ends[1:], MapKind.HALF_ANGLE)


def line_pieces(origin, direction, first: float, last: float) -> CurvePieces:
    flat = []
    for t in (first, last):
        flat += [o + t * d for o, d in zip(origin, direction)]
        flat.append(1.0)
    return CurvePieces(np.array(flat).reshape(1, 2, len(origin) + 1), [first], [last])


def parabola_pieces(origin, x_axis, y_axis, focal: float, first: float,
                    last: float) -> CurvePieces:
    """origin + t^2/(4 f) x_axis + t y_axis: a quadratic; its Bernstein coefficients on
    [first, last] are P(first), P(first) + (last - first)/2 P'(first), P(last)."""
    origin, x_axis, y_axis = np.array(origin), np.array(x_axis), np.array(y_axis)

    def value(t):
        return origin + (t * t / (4 * focal)) * x_axis + t * y_axis

    slope = (first / (2 * focal)) * x_axis + y_axis
    xyz = np.stack([value(first), value(first) + 0.5 * (last - first) * slope, value(last)])
    return CurvePieces(np.column_stack([xyz, np.ones(3)])[None], [first], [last])


def hyperbola_pieces(origin, x_axis, y_axis, a: float, b: float, first: float,
                     last: float) -> CurvePieces:
    """origin + a cosh(t) x_axis + b sinh(t) y_axis. With u = e^t, w = u:
    w P = u origin + (a/2)(u^2 + 1) x_axis + (b/2)(u^2 - 1) y_axis, quadratic in u;
    its Bernstein coefficients on [u0, u1] are f(u0), f(u0) + (u1 - u0)/2 f'(u0), f(u1)."""
    u0, u1 = math.exp(first), math.exp(last)
    origin, x_axis, y_axis = np.array(origin), np.array(x_axis), np.array(y_axis)

    def value(u):
        return u * origin + 0.5 * a * (u * u + 1) * x_axis + 0.5 * b * (u * u - 1) * y_axis

    slope = origin + a * u0 * x_axis + b * u0 * y_axis
    xyz = np.stack([value(u0), value(u0) + 0.5 * (u1 - u0) * slope, value(u1)])
    w = np.array([u0, 0.5 * (u0 + u1), u1])
    return CurvePieces(np.column_stack([xyz, w])[None], [first], [last], MapKind.LOGARITHMIC)


def pole_array(curve, count: int) -> np.ndarray:
    """(count, d) poles 1..count of an OCC Bezier or B-spline curve. OCP gives no bulk
    view of its pole arrays (iterating one costs ~0.3 ms), so they are read one by one,
    into a flat iterator (np.array of a list of tuples costs twice as much)."""
    dim = len(curve.Pole(1).Coord())
    coords = chain.from_iterable(curve.Pole(i).Coord() for i in range(1, count + 1))
    return np.fromiter(coords, np.float64, count * dim).reshape(count, dim)


def weight_array(curve, count: int) -> np.ndarray:
    return np.fromiter((curve.Weight(i) for i in range(1, count + 1)), np.float64, count)


def bezier_control_points(curve) -> np.ndarray:
    """Homogeneous (k, dim + 1) control points of a Geom_BezierCurve / Geom2d_BezierCurve."""
    k = curve.NbPoles()
    poles = pole_array(curve, k)
    if not curve.IsRational():
        return np.column_stack([poles, np.ones(k)])
    w = weight_array(curve, k)
    return np.column_stack([w[:, None] * poles, w])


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


def snapped_to_knots(locate, knot, lo: float, hi: float) -> tuple[float, float]:
    """[lo, hi] with an end that lies on a knot within KNOT_TOLERANCE / 2 moved inward
    onto it, as OCC's B-spline to Bezier splitters do before cutting. `locate` and
    `knot` are the B-spline's LocateU and Knot (a surface's LocateU/UKnot, LocateV/VKnot)."""
    tol = 0.5 * KNOT_TOLERANCE
    i1, i2 = locate(lo, tol)
    if i1 == i2 and knot(i1) > lo:
        lo = knot(i1)
    i1, i2 = locate(hi, tol)
    if i1 == i2 and knot(i1) < hi:
        hi = knot(i1)
    return lo, hi


def bspline_pieces(curve, first: float, last: float) -> CurvePieces:
    """Bezier pieces of a B-spline between first and last. OCC's splitter
    (Geom(2d)Convert_BSplineCurveToBezierCurve) cuts a copy at the ends and raises every
    knot to full multiplicity (knot insertion); its arcs are then runs of degree + 1
    poles of that copy. Done here on the copy directly, its poles are read once rather
    than arc by arc, and the pieces are the splitter's arcs to the bit."""
    # An edge's range may overshoot the curve's domain (or period) by rounding.
    first, last = clamp_to_domain(first, last, curve.FirstParameter(), curve.LastParameter(),
                                  curve.IsPeriodic())
    if last - first < KNOT_TOLERANCE:
        raise ValueError(f"B-spline curve range [{first}, {last}] is shorter than the knot tolerance")
    split = curve.Copy()
    if split.IsPeriodic():
        split.SetNotPeriodic()
    split.Segment(*snapped_to_knots(split.LocateU, split.Knot, first, last))
    degree = split.Degree()
    split.IncreaseMultiplicity(split.FirstUKnotIndex(), split.LastUKnotIndex(), degree)
    count = split.NbKnots() - 1
    knots = [split.Knot(i) for i in range(1, count + 2)]
    runs = np.arange(count)[:, None] * degree + np.arange(degree + 1)
    poles = pole_array(split, count * degree + 1)[runs]
    if split.IsRational():
        weights = weight_array(split, count * degree + 1)[runs]
        polynomial = np.all(np.abs(np.diff(weights, axis=1)) <= WEIGHT_RESOLUTION, axis=1)
        weights[polynomial] = 1.0
    else:
        weights = np.ones(runs.shape)
    points = np.concatenate([weights[..., None] * poles, weights[..., None]], axis=2)
    return CurvePieces(points, knots[:-1], knots[1:])


def curve_pieces(adaptor, first: float, last: float, dim: int,
                 tolerance: float) -> tuple[CurvePieces, float]:
    """The rational Bezier pieces of `adaptor` (an OCC curve adaptor placed in model
    coordinates: BRepAdaptor_Curve, BRepAdaptor_Curve2d, or a Geom(2d)Adaptor_Curve) on
    [first, last], in order, and the conversion error (0.0 when exact).

    `tolerance` bounds the approximation of curves that have no exact form.
    """
    kind = adaptor.GetType()
    if kind == GeomAbs_CurveType.GeomAbs_Line:
        line = adaptor.Line()
        return line_pieces(line.Location().Coord(), line.Direction().Coord(), first, last), 0.0
    if kind == GeomAbs_CurveType.GeomAbs_Circle:
        circle = adaptor.Circle()
        o, x, y = _frame(circle.Position() if dim == 3 else circle.Axis())
        r = circle.Radius()
        return conic_pieces(o, x, y, r, r, first, last), 0.0
    if kind == GeomAbs_CurveType.GeomAbs_Ellipse:
        ellipse = adaptor.Ellipse()
        o, x, y = _frame(ellipse.Position() if dim == 3 else ellipse.Axis())
        return conic_pieces(o, x, y, ellipse.MajorRadius(), ellipse.MinorRadius(), first,
                            last), 0.0
    if kind == GeomAbs_CurveType.GeomAbs_Parabola:
        parabola = adaptor.Parabola()
        o, x, y = _frame(parabola.Position() if dim == 3 else parabola.Axis())
        return parabola_pieces(o, x, y, parabola.Focal(), first, last), 0.0
    if kind == GeomAbs_CurveType.GeomAbs_Hyperbola:
        hyperbola = adaptor.Hyperbola()
        o, x, y = _frame(hyperbola.Position() if dim == 3 else hyperbola.Axis())
        return hyperbola_pieces(o, x, y, hyperbola.MajorRadius(), hyperbola.MinorRadius(),
                                first, last), 0.0
    if kind == GeomAbs_CurveType.GeomAbs_BezierCurve:
        points = bezier_control_points(adaptor.Bezier())
        return CurvePieces(restrict_segment(points, first, last)[None], [first], [last]), 0.0
    if kind == GeomAbs_CurveType.GeomAbs_BSplineCurve:
        return bspline_pieces(adaptor.BSpline(), first, last), 0.0
    return approximate_curve(adaptor, dim, tolerance)


def curve_segments(adaptor, first: float, last: float, dim: int,
                   tolerance: float) -> tuple[list[CurveSegment], float]:
    """`curve_pieces` as a list of CurveSegments, and the conversion error."""
    pieces, error = curve_pieces(adaptor, first, last, dim, tolerance)
    return pieces.segments(), error


def approximate_curve(adaptor, dim: int, tolerance: float) -> tuple[CurvePieces, float]:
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
    return (bspline_pieces(curve, curve.FirstParameter(), curve.LastParameter()),
            float(approx.MaxError()))
