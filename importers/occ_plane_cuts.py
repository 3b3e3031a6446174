"""Does a surface meet a plane face only on the face's edges?

A face A and a plane face B have in common only points of the cut K of A's surface
by B's plane P. Where K is a circle (a sphere; a cylinder or cone whose axis is normal
to P) or straight lines (a plane; a cylinder whose axis lies parallel to P), it is
checked against B's edges in the plane: when every edge either runs along K or keeps
clear of it, K crosses no edge, so each stretch of K between the edges that run along
it lies wholly inside B or wholly outside, and one point of each stretch tells which.
If none lies inside, every point A and B have in common is on an edge of B: a bolt in
its hole, a shaft through a clearance hole, a plate against a plate's side.

Edges that exporters write as B-splines are recognised as lines and circles within the
contact distance (GeomConvert_CurveToAnaCurve); any edge that is neither, or that K
may cross, leaves the question open (the caller then computes the section).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepClass import BRepClass_FaceClassifier
from OCP.GeomAbs import GeomAbs_CurveType as C, GeomAbs_SurfaceType as S
from OCP.GeomAdaptor import GeomAdaptor_Curve
from OCP.GeomConvert import GeomConvert_CurveToAnaCurve
from OCP.gp import gp_Pnt
from OCP.TopAbs import TopAbs_EDGE, TopAbs_OUT
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS

from .vectors import add, cross, dot, norm, scaled, sub, unit, xyz

FULL_TURN = 2.0 * math.pi

# Shares of the contact distance (occ_face_pairs.py shares out the rest): an edge is
# taken for a line or circle within EDGE_SHARE of it, and runs along the cut, or keeps
# clear of it, by CLEARANCE_SHARE of it plus the edge's own tolerance.
EDGE_SHARE = 0.25
CLEARANCE_SHARE = 0.25

# Where a surface meets the plane at a shallow angle, an error in the surface moves
# the cut by that error over the angle's sine: cuts are used only where the surface
# meets the plane at 30 degrees or more.
MIN_CUT_SINE = 0.5


@dataclass(frozen=True)
class Circle:
    """A circle in the plane: centre and radius."""

    centre: tuple
    radius: float


@dataclass(frozen=True)
class Line:
    """A line in the plane: a point and a unit direction."""

    point: tuple
    direction: tuple


@dataclass(frozen=True)
class Segment:
    start: tuple
    end: tuple


@dataclass(frozen=True)
class Arc:
    """A circular edge: centre, radius, its end points and a point between them."""

    centre: tuple
    radius: float
    start: tuple
    middle: tuple
    end: tuple


@dataclass(frozen=True)
class Boxed:
    """An edge known only by its box (corners)."""

    corners: tuple


@dataclass(frozen=True)
class PlaneEdge:
    shape: object
    geometry: Segment | Arc | Boxed
    tolerance: float


def plane_edges(face, distance: float) -> list[PlaneEdge]:
    """The edges of a plane face as segments, arcs, or boxes."""
    edges = []
    explorer = TopExp_Explorer(face, TopAbs_EDGE)
    while explorer.More():
        edge = TopoDS.Edge_s(explorer.Current())
        explorer.Next()
        if BRep_Tool.Degenerated_s(edge):
            continue
        edges.append(PlaneEdge(edge, edge_geometry(edge, EDGE_SHARE * distance),
                               BRep_Tool.Tolerance_s(edge)))
    return edges


def edge_geometry(edge, within: float):
    """A segment or arc within `within` of the edge, else the edge's box."""
    curve = BRepAdaptor_Curve(edge)
    first, last = curve.FirstParameter(), curve.LastParameter()
    kind = curve.GetType()
    if kind == C.GeomAbs_Line:
        return Segment(xyz(curve.Value(first)), xyz(curve.Value(last)))
    centre = radius = None
    if kind == C.GeomAbs_Circle:
        circle = curve.Circle()
        centre, radius = xyz(circle.Location()), circle.Radius()
    elif kind in (C.GeomAbs_BSplineCurve, C.GeomAbs_BezierCurve):
        own = BRep_Tool.Curve_s(edge, 0.0, 1.0)
        if own is not None:
            if GeomConvert_CurveToAnaCurve.ComputeLine_s(own, within, first, last, 0.0, 0.0, 0.0) is not None:
                return Segment(xyz(curve.Value(first)), xyz(curve.Value(last)))
            found = GeomConvert_CurveToAnaCurve.ComputeCircle_s(own, within, first, last, 0.0, 0.0, 0.0)
            if found is not None:
                adaptor = GeomAdaptor_Curve(found)
                if adaptor.GetType() == C.GeomAbs_Circle:
                    centre, radius = xyz(adaptor.Circle().Location()), adaptor.Circle().Radius()
    if centre is not None:
        return Arc(centre, radius, xyz(curve.Value(first)), xyz(curve.Value(0.5 * (first + last))),
                   xyz(curve.Value(last)))
    box = Bnd_Box()
    BRepBndLib.Add_s(edge, box, False)
    x0, y0, z0, x1, y1, z1 = box.Get()
    return Boxed(tuple((x, y, z) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)))


def plane_cut(plane, surface, distance: float, slope: float) -> list[Circle | Line] | None:
    """The cut of an elementary surface (adaptor) by the plane (gp_Pln), where it is a
    circle or lines: [] if the surface misses the plane or a sphere only touches it
    (within `distance`: a point, no curve), None if the cut is another curve (a
    cylinder lying on the plane touches it along a line that is no edge: a drawing
    line, left to the section). `slope` is how far from normal or parallel to the plane an axis may lean
    and still count as such (it moves the cut by less than `distance`)."""
    n, origin = xyz(plane.Axis().Direction()), xyz(plane.Location())
    kind = surface.GetType()

    def height(p):
        return dot(n, sub(p, origin))

    def in_plane(p):
        return sub(p, scaled(n, height(p)))

    if kind == S.GeomAbs_Sphere:
        sphere = surface.Sphere()
        centre = xyz(sphere.Location())
        h = height(centre)
        if abs(h) > sphere.Radius() - distance:
            return []
        radius = math.sqrt(max(0.0, sphere.Radius() ** 2 - h * h))
        # The sphere meets the plane at the angle whose sine is radius / R.
        return [Circle(in_plane(centre), radius)] if radius >= MIN_CUT_SINE * sphere.Radius() else None
    if kind == S.GeomAbs_Plane:
        m = xyz(surface.Plane().Axis().Direction())
        along = cross(n, m)
        if norm(along) < MIN_CUT_SINE:
            return None
        # The point of the two planes nearest the first plane's origin.
        c = dot(m, sub(xyz(surface.Plane().Location()), origin))
        k = dot(n, m)
        point = add(origin, scaled(sub(m, scaled(n, k)), c / (1.0 - k * k)))
        return [Line(point, unit(along))]
    if kind not in (S.GeomAbs_Cylinder, S.GeomAbs_Cone):
        return None
    axis = surface.Cylinder().Axis() if kind == S.GeomAbs_Cylinder else surface.Cone().Axis()
    a, base = xyz(axis.Direction()), xyz(axis.Location())
    lean = dot(a, n)
    if norm(cross(a, n)) <= slope:
        # Axis normal to the plane: a circle about where it pierces the plane.
        centre = in_plane(sub(base, scaled(a, height(base) / lean)))
        if kind == S.GeomAbs_Cylinder:
            return [Circle(centre, surface.Cylinder().Radius())]
        cone = surface.Cone()
        if math.cos(cone.SemiAngle()) < MIN_CUT_SINE:
            return None
        apex = xyz(cone.Apex())
        return [Circle(centre, abs(height(apex) / lean) * math.tan(abs(cone.SemiAngle())))]
    if kind == S.GeomAbs_Cylinder and abs(lean) <= slope:
        # Axis parallel to the plane: the lines where the cylinder dips through it.
        r, h = surface.Cylinder().Radius(), height(base)
        if abs(h) > r + distance:
            return []
        direction = unit(sub(a, scaled(n, lean)))
        side = cross(n, direction)
        offset = math.sqrt(max(0.0, r * r - h * h))
        if offset < MIN_CUT_SINE * r:
            return None  # it meets the plane at the angle whose sine is offset / r
        foot = in_plane(base)
        return [Line(add(foot, scaled(side, offset)), direction),
                Line(add(foot, scaled(side, -offset)), direction)]
    return None


def meets_only_edges(face, plane, edges: list[PlaneEdge], cut: list[Circle | Line],
                     distance: float, window: tuple) -> bool:
    """Does the cut (circles and lines in the face's plane) avoid the inside of the
    plane face, i.e. meet it only on its edges, within `distance`, inside `window` (the
    box (lo, hi) where the two faces' boxes overlap: they have no common point outside
    it)? A line is followed only across the window: edges it crosses outside do not
    matter."""
    n = xyz(plane.Axis().Direction())
    x_axis = xyz(plane.XAxis().Direction())
    frame = (x_axis, cross(n, x_axis))
    for curve in cut:
        span = None
        if isinstance(curve, Line):
            span = clip_line(curve, window)
            if span is None:
                continue
        points = stretch_points(curve, edges, distance, frame, span)
        if points is None:
            return False
        for p in points:
            if BRepClass_FaceClassifier(face, gp_Pnt(*p), distance).State() != TopAbs_OUT:
                return False
    return True


def clip_line(line: Line, window: tuple):
    """The parameter interval (t0, t1) of the line inside the box (lo, hi), or None."""
    t0, t1 = -math.inf, math.inf
    for k in range(3):
        d, p = line.direction[k], line.point[k]
        lo, hi = window[0][k], window[1][k]
        if abs(d) < 1e-300:
            if p < lo or p > hi:
                return None
            continue
        a, b = (lo - p) / d, (hi - p) / d
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return (t0, t1) if t0 <= t1 else None


def _extent_along(line: Line, geometry) -> tuple[float, float]:
    """The interval of parameters along the line that the edge's points project to."""
    if isinstance(geometry, Segment):
        ts = [dot(sub(p, line.point), line.direction) for p in (geometry.start, geometry.end)]
    elif isinstance(geometry, Arc):
        t = dot(sub(geometry.centre, line.point), line.direction)
        ts = [t - geometry.radius, t + geometry.radius]
    else:
        ts = [dot(sub(c, line.point), line.direction) for c in geometry.corners]
    return min(ts), max(ts)


def stretch_points(curve, edges: list[PlaneEdge], distance: float, frame, span=None):
    """One point inside each stretch of the cut curve between the edges that run along
    it (for a line, within the parameter interval `span`), or None if an edge may cross
    the curve (there)."""
    along = []
    for edge in edges:
        slack = CLEARANCE_SHARE * distance + edge.tolerance
        if span is not None:
            t0, t1 = _extent_along(curve, edge.geometry)
            if t1 < span[0] - slack or t0 > span[1] + slack:
                continue
        found = (on_circle if isinstance(curve, Circle) else on_line)(curve, edge.geometry, slack, frame)
        if found is None:
            return None
        if found is not False:
            along.append(found)
    if isinstance(curve, Circle):
        return circle_gaps(curve, along, distance, frame)
    return line_gaps(curve, along, distance, span)


def _distance_to_box(p, corners) -> float:
    lo = [min(c[k] for c in corners) for k in range(3)]
    hi = [max(c[k] for c in corners) for k in range(3)]
    return math.sqrt(sum(max(lo[k] - p[k], 0.0, p[k] - hi[k]) ** 2 for k in range(3)))


def _distance_to_segment(p, a, b) -> float:
    ab = sub(b, a)
    t = dot(sub(p, a), ab) / max(dot(ab, ab), 1e-300)
    return norm(sub(p, add(a, scaled(ab, min(1.0, max(0.0, t))))))


def _angle(p, centre, frame) -> float:
    r = sub(p, centre)
    return math.atan2(dot(r, frame[1]), dot(r, frame[0])) % FULL_TURN


def on_circle(circle: Circle, geometry, slack: float, frame):
    """The angular interval (start, length) of an edge that runs along the circle,
    False for an edge clear of it, None for one that may cross it."""
    o, rho = circle.centre, circle.radius
    if isinstance(geometry, Arc):
        offset = norm(sub(geometry.centre, o))
        if offset <= slack and abs(geometry.radius - rho) <= slack:
            start = _angle(geometry.start, o, frame)
            length = (_angle(geometry.end, o, frame) - start) % FULL_TURN
            if norm(sub(geometry.start, geometry.end)) <= slack:
                return (0.0, FULL_TURN)
            if (_angle(geometry.middle, o, frame) - start) % FULL_TURN > length:
                # Runs clockwise in the plane's frame: the same arc from its end.
                start, length = _angle(geometry.end, o, frame), FULL_TURN - length
            return (start, length)
        near, far = abs(geometry.radius - offset), geometry.radius + offset
    elif isinstance(geometry, Segment):
        near = _distance_to_segment(o, geometry.start, geometry.end)
        far = max(norm(sub(geometry.start, o)), norm(sub(geometry.end, o)))
    else:
        near = _distance_to_box(o, geometry.corners)
        far = max(norm(sub(c, o)) for c in geometry.corners)
    return False if far < rho - slack or near > rho + slack else None


def on_line(line: Line, geometry, slack: float, frame):
    """The interval (t0, t1) along the line of an edge that runs along it, False for an
    edge clear of it, None for one that may cross it."""
    n = cross(frame[0], frame[1])
    side = cross(n, line.direction)

    def across(p):
        return dot(sub(p, line.point), side)

    if isinstance(geometry, Segment):
        f0, f1 = across(geometry.start), across(geometry.end)
        if abs(f0) <= slack and abs(f1) <= slack:
            t0 = dot(sub(geometry.start, line.point), line.direction)
            t1 = dot(sub(geometry.end, line.point), line.direction)
            return (min(t0, t1), max(t0, t1))
        lo, hi = min(f0, f1), max(f0, f1)
    elif isinstance(geometry, Arc):
        f = across(geometry.centre)
        lo, hi = f - geometry.radius, f + geometry.radius
    else:
        values = [across(c) for c in geometry.corners]
        lo, hi = min(values), max(values)
    return False if lo > slack or hi < -slack else None


def circle_gaps(circle: Circle, along: list[tuple[float, float]], distance: float, frame):
    """A point in each stretch of the circle that no interval covers."""
    step = distance / max(circle.radius, distance)  # angles closer than this touch
    intervals = sorted(along)
    if not intervals:
        mids = [0.0]
    else:
        mids = []
        reach = intervals[0][0] + intervals[0][1]
        for start, length in intervals[1:]:
            if start > reach + step:
                mids.append(0.5 * (reach + start))
            reach = max(reach, start + length)
        wrap = intervals[0][0] + FULL_TURN
        if wrap > reach + step:
            mids.append(0.5 * (reach + wrap))
    o, (x, y) = circle.centre, frame
    return [add(o, add(scaled(x, circle.radius * math.cos(t)), scaled(y, circle.radius * math.sin(t))))
            for t in mids]


def line_gaps(line: Line, along: list[tuple[float, float]], distance: float, span):
    """A point in each stretch of the line within `span` that no interval covers and
    that is longer than `distance` (a shorter one at an end of `span` lies within
    `distance` of the window's side, beyond which the faces have no common point)."""
    mids = []
    reach = span[0]
    for t0, t1 in sorted(along) + [(span[1], span[1])]:
        if t0 > reach + distance:
            mids.append(0.5 * (reach + min(t0, span[1])))
        reach = max(reach, t1)
        if reach >= span[1]:
            break
    return [add(line.point, scaled(line.direction, t)) for t in mids]
