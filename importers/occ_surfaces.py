"""OpenCASCADE surfaces as exact rational Bezier patches over a face's (u, v) bounds.

Every elementary surface is a sum of separable terms f(u) g(v) V with f, g among
1, the parameter itself, cos and sin of it (OCC's parametrisations, ElSLib):
    plane     O + u X + v Y
    cylinder  O + R (cos u X + sin u Y) + v Z
    cone      O + (R + v sin a)(cos u X + sin u Y) + v cos a Z
    sphere    O + R cos v (cos u X + sin u Y) + R sin v Z
    torus     O + (R + r cos v)(cos u X + sin u Y) + r sin v Z
On a linear axis (1, t) are degree-1 Bernstein functions; on an angular axis (1, cos,
sin) are the homogeneous quadratics of the exact arc (weights 1, cos h, 1). A patch's
homogeneous control point is then sum_terms f_k g_l V and its weight w_k w_l, exactly.
Surfaces of revolution and extrusion combine an exact basis curve (occ_curves) with an
angular or linear axis the same way; Bezier and B-spline surfaces split at their knots.
Offset and other surfaces are approximated in the same parameters, error reported.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain

import numpy as np
from OCP.GeomAbs import GeomAbs_C0, GeomAbs_SurfaceType as S

from illustrator import bernstein
from illustrator.scene import MapKind, ParameterMap, Patch, Quadric

from .occ_curves import (KNOT_TOLERANCE, angular_factors, arc_ends, clamp_to_domain, curve_segments,
                         snapped_to_knots)

# Approximation of surfaces with no exact rational form (offset surfaces, ...).
APPROX_MAX_DEGREE = 8
APPROX_MAX_SEGMENTS = 100


@dataclass(frozen=True)
class Axis:
    """The parameter intervals of a patch axis (one map per piece) and the Bernstein
    coefficients, on each piece, of the functions a surface is built from: '1' (which
    is also the weight), 't', or 'cos' and 'sin', as (pieces, coefficients) arrays."""

    maps: list[ParameterMap]
    factors: dict[str, np.ndarray]


def linear_axis(lo: float, hi: float) -> Axis:
    return Axis([ParameterMap(lo, hi)], {"1": np.ones((1, 2)), "t": np.array([[lo, hi]])})


def angular_axis(lo: float, hi: float) -> Axis:
    ends = arc_ends(lo, hi)
    one, cos, sin = angular_factors(ends)
    return Axis([ParameterMap(a, b, MapKind.HALF_ANGLE) for a, b in zip(ends[:-1], ends[1:])],
                {"1": np.array(one), "cos": np.array(cos), "sin": np.array(sin)})


def separable_patches(u_axis: Axis, v_axis: Axis, terms: list[tuple[str, str, np.ndarray]]) -> list[Patch]:
    """Patches of sum_terms f(u) g(v) V over every pair of axis pieces, all pairs in
    one array."""
    def outer(f, g):
        return u_axis.factors[f][:, None, :, None] * v_axis.factors[g][None, :, None, :]

    xyz = sum(outer(f, g)[..., None] * np.asarray(vec, float) for f, g, vec in terms)
    points = np.concatenate([xyz, outer("1", "1")[..., None]], axis=4)
    return [Patch(points[i, j], um, vm) for i, um in enumerate(u_axis.maps)
            for j, vm in enumerate(v_axis.maps)]


def _frame(position):
    """Origin and axes X, Y, Z of a gp_Ax3 (possibly left-handed: Y is taken as given)."""
    return np.array([position.Location().Coord(), position.XDirection().Coord(),
                     position.YDirection().Coord(), position.Direction().Coord()])


def surface_pole_array(surface, m: int, n: int) -> np.ndarray:
    """(m, n, 3) poles of an OCC Bezier or B-spline surface, read one by one (OCP has no
    bulk view of its pole arrays) into a flat iterator."""
    coords = chain.from_iterable(surface.Pole(i, j).Coord() for i in range(1, m + 1) for j in range(1, n + 1))
    return np.fromiter(coords, np.float64, m * n * 3).reshape(m, n, 3)


def surface_weight_array(surface, m: int, n: int) -> np.ndarray:
    weights = (surface.Weight(i, j) for i in range(1, m + 1) for j in range(1, n + 1))
    return np.fromiter(weights, np.float64, m * n).reshape(m, n)


def homogeneous(poles: np.ndarray, weights: np.ndarray) -> np.ndarray:
    return np.concatenate([weights[..., None] * poles, weights[..., None]], axis=-1)


def bezier_surface_points(surface) -> np.ndarray:
    """Homogeneous (m, n, 4) control points of a Geom_BezierSurface."""
    m, n = surface.NbUPoles(), surface.NbVPoles()
    poles = surface_pole_array(surface, m, n)
    rational = surface.IsURational() or surface.IsVRational()
    return homogeneous(poles, surface_weight_array(surface, m, n) if rational else np.ones((m, n)))


def polynomial_patches(weights: np.ndarray) -> np.ndarray:
    """Which of the (nu, nv, m, n) patch weights Geom_BezierSurface takes for polynomial
    (no neighbouring weights further apart than the first one's spacing, OCC's Epsilon):
    the splitter's patches then weigh 1 everywhere."""
    du = np.abs(np.diff(weights, axis=2)) > np.spacing(np.abs(weights[:, :, :-1, :]))
    dv = np.abs(np.diff(weights, axis=3)) > np.spacing(np.abs(weights[:, :, :, :-1]))
    return ~(du.any(axis=(2, 3)) | dv.any(axis=(2, 3)))


def restrict_patch(points: np.ndarray, u: tuple[float, float], v: tuple[float, float]) -> np.ndarray:
    """Control points of the sub-patch [u0, u1] x [v0, v1] of a patch on [0, 1]^2."""
    out = np.array(points)
    if u != (0.0, 1.0):
        out = np.stack([np.column_stack([bernstein.restrict(out[:, j, c], *u) for c in range(4)])
                        for j in range(out.shape[1])], axis=1)
    if v != (0.0, 1.0):
        out = np.stack([np.column_stack([bernstein.restrict(out[i, :, c], *v) for c in range(4)])
                        for i in range(out.shape[0])], axis=0)
    return out


def bspline_patches(surface, u0: float, u1: float, v0: float, v1: float) -> list[Patch]:
    """Bezier patches of a B-spline surface over [u0, u1] x [v0, v1], split at knots.
    As OCC's GeomConvert_BSplineSurfaceToBezierSurface does: a copy cut at the ends,
    every knot raised to full multiplicity, each patch a block of its poles; here the
    poles are read once for all patches rather than patch by patch."""
    # A face's parameter box may overshoot the surface's domain (or, periodic, its first
    # period) by rounding; knot insertion only works inside, and a sliver past the end
    # of a period would come back as a wrong extra patch.
    uf, ul, vf, vl = surface.Bounds()
    wanted = (u0, u1, v0, v1)
    u0, u1 = clamp_to_domain(u0, u1, uf, ul, surface.IsUPeriodic())
    v0, v1 = clamp_to_domain(v0, v1, vf, vl, surface.IsVPeriodic())
    if u1 - u0 < KNOT_TOLERANCE or v1 - v0 < KNOT_TOLERANCE:
        raise ValueError(f"B-spline surface box [{u0}, {u1}] x [{v0}, {v1}] is thinner than "
                         "the knot tolerance")
    split = surface.Copy()
    split.Segment(*snapped_to_knots(split.LocateU, split.UKnot, u0, u1),
                  *snapped_to_knots(split.LocateV, split.VKnot, v0, v1))
    du, dv = split.UDegree(), split.VDegree()
    split.IncreaseUMultiplicity(split.FirstUKnotIndex(), split.LastUKnotIndex(), du)
    split.IncreaseVMultiplicity(split.FirstVKnotIndex(), split.LastVKnotIndex(), dv)
    nu, nv = split.NbUKnots() - 1, split.NbVKnots() - 1
    uk = [split.UKnot(i) for i in range(1, nu + 2)]
    vk = [split.VKnot(j) for j in range(1, nv + 2)]
    rows = (np.arange(nu)[:, None] * du + np.arange(du + 1))[:, None, :, None]
    cols = (np.arange(nv)[:, None] * dv + np.arange(dv + 1))[None, :, None, :]
    poles = surface_pole_array(split, nu * du + 1, nv * dv + 1)[rows, cols]
    if split.IsURational() or split.IsVRational():
        weights = surface_weight_array(split, nu * du + 1, nv * dv + 1)[rows, cols]
        weights[polynomial_patches(weights)] = 1.0
    else:
        weights = np.ones(poles.shape[:-1])
    blocks = homogeneous(poles, weights)
    # A non-periodic face's pcurves may run outside the surface's domain (within the
    # edge tolerance; exported STEP files overshoot by up to 1e-3 of the range), and OCC
    # evaluates the end spans' polynomials there. Extending the end patches the same way
    # (exact polynomial continuation) leaves no uncovered sliver inside the trim loops.
    # (Found by the tiling check of importers/occ_check.py, e.g. 11752.stp face 405.)
    ue = (min(wanted[0], uk[0]), max(wanted[1], uk[-1])) if not surface.IsUPeriodic() else (uk[0], uk[-1])
    ve = (min(wanted[2], vk[0]), max(wanted[3], vk[-1])) if not surface.IsVPeriodic() else (vk[0], vk[-1])
    patches = []
    for i in range(nu):
        ua, ub = uk[i], uk[i + 1]
        ua_e, ub_e = (ue[0] if i == 0 else ua), (ue[1] if i == nu - 1 else ub)
        for j in range(nv):
            va, vb = vk[j], vk[j + 1]
            va_e, vb_e = (ve[0] if j == 0 else va), (ve[1] if j == nv - 1 else vb)
            points = blocks[i, j]
            if (ua_e, ub_e, va_e, vb_e) != (ua, ub, va, vb):
                points = restrict_patch(points, ((ua_e - ua) / (ub - ua), (ub_e - ua) / (ub - ua)),
                                        ((va_e - va) / (vb - va), (vb_e - va) / (vb - va)))
            patches.append(Patch(points, ParameterMap(ua_e, ub_e), ParameterMap(va_e, vb_e)))
    return patches


def revolution_patches(adaptor, u0, u1, v0, v1, tolerance) -> tuple[list[Patch], float]:
    """Rotate each exact segment of the meridian about the axis: a point p goes to
    O + a + cos(u) r + sin(u) (Z x r), with a, r the axial and radial parts of p - O,
    all linear in p, hence in its homogeneous control points."""
    axis = adaptor.AxeOfRevolution()
    origin, z = np.array(axis.Location().Coord()), np.array(axis.Direction().Coord())
    segments, error = curve_segments(adaptor.BasisCurve(), v0, v1, 3, tolerance)
    patches = []
    turns = angular_axis(u0, u1)
    for i, u_map in enumerate(turns.maps):
        one, cos, sin = (turns.factors[f][i] for f in ("1", "cos", "sin"))
        for seg in segments:
            q = seg.control_points
            w = q[:, 3]
            rel = q[:, :3] - w[:, None] * origin
            axial = (rel @ z)[:, None] * z
            radial = rel - axial
            turned = np.cross(z, radial)
            xyz = (np.einsum("k,lc->klc", one, w[:, None] * origin + axial)
                   + np.einsum("k,lc->klc", cos, radial) + np.einsum("k,lc->klc", sin, turned))
            weights = np.outer(one, w)
            patches.append(Patch(np.concatenate([xyz, weights[..., None]], axis=2), u_map, seg.map))
    return patches, error


def extrusion_patches(adaptor, u0, u1, v0, v1, tolerance) -> tuple[list[Patch], float]:
    """C(u) + v D: each exact segment of C swept linearly along D."""
    d = np.array(adaptor.Direction().Coord())
    segments, error = curve_segments(adaptor.BasisCurve(), u0, u1, 3, tolerance)
    patches = []
    for seg in segments:
        q = seg.control_points
        w = q[:, 3]
        xyz = np.stack([q[:, :3] + (w * v)[:, None] * d for v in (v0, v1)], axis=1)
        weights = np.stack([w, w], axis=1)
        patches.append(Patch(np.concatenate([xyz, weights[..., None]], axis=2), seg.map,
                             ParameterMap(v0, v1)))
    return patches, error


def approximate_patches(adaptor, u0, u1, v0, v1, tolerance) -> tuple[list[Patch], float]:
    """A B-spline surface in the same parameters within `tolerance`; `adaptor` is the
    face's BRepAdaptor_Surface (placed, and bounded to the face's parameter box)."""
    from OCP.GeomConvert import GeomConvert_ApproxSurface

    # C0, not C1: the offset of a surface that is only C1 at a knot is only C0 there,
    # and asked for C1, OCC's approximation misses it by far more than the MaxError it
    # reports (offset of a C1 B-spline at distance 0.5: 7e-3 measured, 2e-7 reported;
    # tests/test_import_surface_types.py). Asked for C0 it cuts at the knot and holds.
    # Our patches are separate Bezier pieces meeting C0 anyway.
    approx = GeomConvert_ApproxSurface(adaptor, tolerance, GeomAbs_C0, GeomAbs_C0,
                                       APPROX_MAX_DEGREE, APPROX_MAX_DEGREE, APPROX_MAX_SEGMENTS, 0)
    if not approx.HasResult():
        raise ValueError("OpenCASCADE found no approximation of a surface")
    return bspline_patches(approx.Surface(), u0, u1, v0, v1), float(approx.MaxError())


SURFACE_NAMES = {
    S.GeomAbs_Plane: "plane", S.GeomAbs_Cylinder: "cylinder", S.GeomAbs_Cone: "cone",
    S.GeomAbs_Sphere: "sphere", S.GeomAbs_Torus: "torus",
    S.GeomAbs_BezierSurface: "bezier", S.GeomAbs_BSplineSurface: "bspline",
    S.GeomAbs_SurfaceOfRevolution: "revolution", S.GeomAbs_SurfaceOfExtrusion: "extrusion",
    S.GeomAbs_OffsetSurface: "offset", S.GeomAbs_OtherSurface: "other",
}


def surface_quadric(adaptor) -> Quadric | None:
    """The face's surface as a Quadric where it is a plane, cylinder, cone, sphere or
    torus (the same frame and numbers its patches are built from), else None."""
    kind = adaptor.GetType()
    if kind == S.GeomAbs_Plane:
        return Quadric("plane", _frame(adaptor.Plane().Position()))
    if kind == S.GeomAbs_Cylinder:
        c = adaptor.Cylinder()
        return Quadric("cylinder", _frame(c.Position()), c.Radius())
    if kind == S.GeomAbs_Cone:
        c = adaptor.Cone()
        return Quadric("cone", _frame(c.Position()), c.RefRadius(), c.SemiAngle())
    if kind == S.GeomAbs_Sphere:
        s = adaptor.Sphere()
        return Quadric("sphere", _frame(s.Position()), s.Radius())
    if kind == S.GeomAbs_Torus:
        t = adaptor.Torus()
        return Quadric("torus", _frame(t.Position()), t.MajorRadius(), minor_radius=t.MinorRadius())
    return None


def surface_patches(adaptor, u0: float, u1: float, v0: float, v1: float,
                    tolerance: float) -> tuple[str, list[Patch], float]:
    """(surface type name, patches covering [u0,u1] x [v0,v1], conversion error) of a
    face's BRepAdaptor_Surface (geometry placed in model coordinates)."""
    kind = adaptor.GetType()
    name = SURFACE_NAMES.get(kind, "other")
    if kind == S.GeomAbs_Plane:
        o, x, y, _ = _frame(adaptor.Plane().Position())
        return name, separable_patches(linear_axis(u0, u1), linear_axis(v0, v1),
                                       [("1", "1", o), ("t", "1", x), ("1", "t", y)]), 0.0
    if kind == S.GeomAbs_Cylinder:
        c = adaptor.Cylinder()
        o, x, y, z = _frame(c.Position())
        r = c.Radius()
        return name, separable_patches(angular_axis(u0, u1), linear_axis(v0, v1),
                                       [("1", "1", o), ("cos", "1", r * x), ("sin", "1", r * y),
                                        ("1", "t", z)]), 0.0
    if kind == S.GeomAbs_Cone:
        c = adaptor.Cone()
        o, x, y, z = _frame(c.Position())
        r, a = c.RefRadius(), c.SemiAngle()
        sa, ca = np.sin(a), np.cos(a)
        return name, separable_patches(angular_axis(u0, u1), linear_axis(v0, v1),
                                       [("1", "1", o), ("cos", "1", r * x), ("cos", "t", sa * x),
                                        ("sin", "1", r * y), ("sin", "t", sa * y),
                                        ("1", "t", ca * z)]), 0.0
    if kind == S.GeomAbs_Sphere:
        s = adaptor.Sphere()
        o, x, y, z = _frame(s.Position())
        r = s.Radius()
        return name, separable_patches(angular_axis(u0, u1), angular_axis(v0, v1),
                                       [("1", "1", o), ("cos", "cos", r * x), ("sin", "cos", r * y),
                                        ("1", "sin", r * z)]), 0.0
    if kind == S.GeomAbs_Torus:
        t = adaptor.Torus()
        o, x, y, z = _frame(t.Position())
        big, small = t.MajorRadius(), t.MinorRadius()
        return name, separable_patches(angular_axis(u0, u1), angular_axis(v0, v1),
                                       [("1", "1", o), ("cos", "1", big * x), ("cos", "cos", small * x),
                                        ("sin", "1", big * y), ("sin", "cos", small * y),
                                        ("1", "sin", small * z)]), 0.0
    if kind == S.GeomAbs_BezierSurface:
        points = bezier_surface_points(adaptor.Bezier())
        return name, [Patch(restrict_patch(points, (u0, u1), (v0, v1)), ParameterMap(u0, u1),
                            ParameterMap(v0, v1))], 0.0
    if kind == S.GeomAbs_BSplineSurface:
        return name, bspline_patches(adaptor.BSpline(), u0, u1, v0, v1), 0.0
    if kind == S.GeomAbs_SurfaceOfRevolution:
        return (name, *revolution_patches(adaptor, u0, u1, v0, v1, tolerance))
    if kind == S.GeomAbs_SurfaceOfExtrusion:
        return (name, *extrusion_patches(adaptor, u0, u1, v0, v1, tolerance))
    return (name, *approximate_patches(adaptor, u0, u1, v0, v1, tolerance))
