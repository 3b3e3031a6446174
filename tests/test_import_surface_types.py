"""Every surface type OCC knows converts, measured against OCC (`importers.occ_check`):
plane, cylinder, cone, sphere, torus, surfaces of revolution and of linear extrusion,
Bezier (polynomial and rational), B-spline (polynomial and rational) exactly, to 1e-9;
offset surfaces approximated within the stated tolerance, the reached error recorded on
the face and named in one warning. Parts are made here with CadQuery and OCP and loaded
in memory through `importers.load`; full revolutions and partial faces, poles, seams,
holes, and off-axis cuts whose trims are not iso-parametric on periodic surfaces."""

import math
import warnings
from collections import Counter

import numpy as np
import pytest

cq = pytest.importorskip("cadquery")

from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_NurbsConvert  # noqa: E402
from OCP.Geom import Geom_BezierSurface, Geom_BSplineSurface, Geom_OffsetSurface  # noqa: E402
from OCP.gp import gp_Pnt  # noqa: E402
from OCP.TColgp import TColgp_Array2OfPnt  # noqa: E402
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal, TColStd_Array2OfReal  # noqa: E402

import importers  # noqa: E402
from importers.occ_check import measure_scene, parts_of  # noqa: E402
from importers.occ_shapes import RELATIVE_APPROXIMATION_TOLERANCE  # noqa: E402

EXACT = 1e-9


def convert(obj):
    """(scene, report, approximation warnings) of an in-memory shape; the report must
    find nothing beyond 1e-9 (approximated faces: beyond their stated error)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = importers.load(obj)
    report = measure_scene(parts_of(obj), scene, samples_per_face=100, rng=np.random.default_rng(7))
    problems = report.problems()
    assert not problems, "; ".join(problems[:10])
    return scene, report, [str(w.message) for w in caught if "approximated" in str(w.message)]


def types(scene) -> Counter:
    return Counter(f.surface_type for f in scene.faces)


def exact(scene, report, warned):
    assert all(f.conversion_error == 0 for f in scene.faces)
    assert all(e.conversion_error == 0 for e in scene.edges)
    assert not warned
    assert report.worst_face().deviation <= EXACT


def face_of(scene, kind):
    found = [f for f in scene.faces if f.surface_type == kind]
    assert found, f"no {kind} face among {types(scene)}"
    return found


def u_span(face) -> float:
    return max(max(p.u_map.lo, p.u_map.hi) for p in face.patches) - \
        min(min(p.u_map.lo, p.u_map.hi) for p in face.patches)


def v_span(face) -> float:
    return max(max(p.v_map.lo, p.v_map.hi) for p in face.patches) - \
        min(min(p.v_map.lo, p.v_map.hi) for p in face.patches)


def non_iso_trims(face) -> list:
    """Trim segments that run along neither u nor v (their control points vary in both)."""
    out = []
    for loop in face.loops:
        for seg in loop.segments:
            uv = seg.control_points[:, :2] / seg.control_points[:, 2:]
            if np.ptp(uv[:, 0]) > 1e-6 and np.ptp(uv[:, 1]) > 1e-6:
                out.append(seg)
    return out


# ---------------------------------------------------------------- analytic surfaces

def test_plane_and_cylinder_box_with_hole():
    scene, report, warned = convert(cq.Workplane().box(20, 16, 5).faces(">Z").workplane().hole(6))
    assert types(scene) == Counter(plane=6, cylinder=1)
    exact(scene, report, warned)
    cylinder, = face_of(scene, "cylinder")
    assert u_span(cylinder) == pytest.approx(2 * math.pi)  # a full revolution, with a seam
    assert sum(e.seam for e in scene.edges) == 1
    holed = [f for f in face_of(scene, "plane") if len(f.loops) == 2]
    assert len(holed) == 2  # top and bottom, each an outer loop and a hole
    for f in holed:
        assert [l.is_outer for l in f.loops] == [True, False]


def test_filleted_box_partial_cylinders_spheres_tori():
    part = cq.Workplane().box(10, 8, 6).faces(">Z").workplane().hole(3).edges().fillet(1)
    scene, report, warned = convert(part)
    kinds = types(scene)
    assert kinds["plane"] == 6 and kinds["cylinder"] >= 12 and kinds["sphere"] == 8 and kinds["torus"] == 2
    exact(scene, report, warned)
    for sphere in face_of(scene, "sphere"):  # octants: partial in u and in v
        assert u_span(sphere) < math.pi and v_span(sphere) < math.pi


def test_smooth_flags_on_a_filleted_box():
    """Vertical edges filleted: the fillets' boundary lines are smooth (G1), the edges
    of the top and bottom faces are sharp."""
    scene, report, warned = convert(cq.Workplane().box(10, 8, 6).edges("|Z").fillet(1))
    exact(scene, report, warned)
    kinds = [f.surface_type for f in scene.faces]
    for edge in scene.edges:
        pair = sorted(kinds[i] for i in edge.faces)
        if pair == ["cylinder", "plane"]:
            ends = [seg.control_points[[0, -1], :3] / seg.control_points[[0, -1], 3:] for seg in edge.segments]
            vertical = all(abs(e[1][2] - e[0][2]) > 1 for e in ends)
            assert edge.smooth == vertical, (edge.faces, ends)
        else:
            assert pair == ["plane", "plane"] and not edge.smooth
    assert sum(e.smooth for e in scene.edges) == 8
    assert not any(e.seam for e in scene.edges)


@pytest.mark.parametrize("angle", [360, 250])
def test_cone_full_and_partial(angle):
    scene, report, warned = convert(cq.Solid.makeCone(5, 2, 8, angleDegrees=angle))
    cone, = face_of(scene, "cone")
    exact(scene, report, warned)
    assert u_span(cone) == pytest.approx(math.radians(angle))


def test_cone_with_apex():
    scene, report, warned = convert(cq.Solid.makeCone(5, 0, 8))
    assert types(scene) == Counter(cone=1, plane=1)
    exact(scene, report, warned)


def test_sphere_with_poles():
    scene, report, warned = convert(cq.Solid.makeSphere(5, angleDegrees1=-90, angleDegrees2=90))
    sphere, = face_of(scene, "sphere")
    exact(scene, report, warned)
    assert u_span(sphere) == pytest.approx(2 * math.pi) and v_span(sphere) == pytest.approx(math.pi)
    assert len(scene.edges) == 1 and scene.edges[0].seam  # the poles are degenerate edges


def test_partial_sphere():
    scene, report, warned = convert(cq.Solid.makeSphere(5, angleDegrees1=-30, angleDegrees2=60,
                                                         angleDegrees3=200))
    sphere, = face_of(scene, "sphere")
    exact(scene, report, warned)
    assert u_span(sphere) == pytest.approx(math.radians(200))
    assert v_span(sphere) == pytest.approx(math.radians(90))


@pytest.mark.parametrize("cutter", ["tilted box", "off-axis cylinder"])
def test_sphere_cut_off_axis(cutter):
    """Off-axis cuts trim a periodic surface along curves that are not iso-lines (a
    circle seen in (u, v), or OCC's B-spline pcurve of a sphere/cylinder intersection)."""
    sphere = cq.Workplane().sphere(5)
    if cutter == "tilted box":
        tool = cq.Workplane().box(10, 10, 10).translate((0, 0, 7)).rotate((0, 0, 0), (1, 0.3, 0), 35)
    else:
        tool = cq.Workplane("YZ").center(1.5, 0.7).circle(2).extrude(10, both=True)
    scene, report, warned = convert(sphere.cut(tool))
    exact(scene, report, warned)
    sphere_face, = face_of(scene, "sphere")
    assert non_iso_trims(sphere_face)


def test_torus_full():
    scene, report, warned = convert(cq.Solid.makeTorus(10, 2))
    torus, = face_of(scene, "torus")
    exact(scene, report, warned)
    assert u_span(torus) == pytest.approx(2 * math.pi) and v_span(torus) == pytest.approx(2 * math.pi)


def test_torus_partial_fillet_of_a_hole():
    part = cq.Workplane().box(20, 20, 6).faces(">Z").workplane().hole(8).faces(">Z").edges("%CIRCLE").fillet(1.5)
    scene, report, warned = convert(part)
    torus, = face_of(scene, "torus")
    exact(scene, report, warned)
    assert u_span(torus) == pytest.approx(2 * math.pi) and v_span(torus) < math.pi


# ---------------------------------------------------------------- swept surfaces

SPLINE_PROFILE = [(2, 0), (4, 3), (3, 6), (2, 8)]


@pytest.mark.parametrize("angle", [360, 270])
def test_surface_of_revolution(angle):
    """A spline profile revolved: a Geom_SurfaceOfRevolution, full and partial."""
    part = (cq.Workplane("XZ").moveTo(*SPLINE_PROFILE[0]).spline(SPLINE_PROFILE[1:], includeCurrent=True)
            .lineTo(0, 8).lineTo(0, 0).close().revolve(angle, (0, 0, 0), (0, 1, 0)))
    scene, report, warned = convert(part)
    revolution, = face_of(scene, "revolution")
    exact(scene, report, warned)
    assert u_span(revolution) == pytest.approx(math.radians(angle))


def test_surface_of_linear_extrusion():
    part = cq.Workplane().spline([(0, 0), (5, 2), (8, -1), (4, -5)], includeCurrent=False).close().extrude(5)
    scene, report, warned = convert(part)
    assert types(scene)["extrusion"] == 1
    exact(scene, report, warned)


def test_extrusion_with_a_hole():
    """An extruded spline outline with a hole: trimmed extrusion and planar faces."""
    part = (cq.Workplane().spline([(0, 0), (10, 3), (14, -2), (7, -9)], includeCurrent=False).close()
            .extrude(4).faces(">Z").workplane().center(1, -1).hole(2))
    scene, report, warned = convert(part)
    assert types(scene)["extrusion"] == 1 and types(scene)["cylinder"] == 1
    exact(scene, report, warned)


# ---------------------------------------------------------------- free-form surfaces (OCP)

def poles(m: int, n: int) -> TColgp_Array2OfPnt:
    out = TColgp_Array2OfPnt(1, m, 1, n)
    for i in range(m):
        for j in range(n):
            out.SetValue(i + 1, j + 1, gp_Pnt(2.0 * i, 1.5 * j, 0.4 * math.sin(i) * math.cos(0.7 * j) + 0.1 * i * j))
    return out


def weights(m: int, n: int) -> TColStd_Array2OfReal:
    out = TColStd_Array2OfReal(1, m, 1, n)
    for i in range(m):
        for j in range(n):
            out.SetValue(i + 1, j + 1, 1.0 + 0.5 * ((i * j + i) % 3))
    return out


def knots(values, multiplicities):
    k, m = TColStd_Array1OfReal(1, len(values)), TColStd_Array1OfInteger(1, len(values))
    for i, (v, mult) in enumerate(zip(values, multiplicities)):
        k.SetValue(i + 1, v)
        m.SetValue(i + 1, mult)
    return k, m


def bspline_surface(rational: bool, v_multiplicity: int = 2) -> Geom_BSplineSurface:
    """Degree 3 x 2 over non-uniform knots: 3 spans in u, 2 in v (C0 in v when the
    inner v knot is doubled)."""
    nv = 3 + v_multiplicity
    uk, um = knots([0.0, 0.3, 1.2, 2.0], [4, 1, 1, 4])
    vk, vm = knots([0.0, 0.4, 1.0], [3, v_multiplicity, 3])
    if rational:
        return Geom_BSplineSurface(poles(6, nv), weights(6, nv), uk, vk, um, vm, 3, 2)
    return Geom_BSplineSurface(poles(6, nv), uk, vk, um, vm, 3, 2)


def make_face(surface):
    return BRepBuilderAPI_MakeFace(surface, 1e-7).Face()


@pytest.mark.parametrize("rational", [False, True])
def test_bezier_surface(rational):
    surface = Geom_BezierSurface(poles(4, 3), weights(4, 3)) if rational else Geom_BezierSurface(poles(4, 3))
    scene, report, warned = convert(make_face(surface))
    assert types(scene) == Counter(bezier=1)
    exact(scene, report, warned)
    w = scene.faces[0].patches[0].control_points[..., 3]
    assert (np.ptp(w) > 0) == rational


@pytest.mark.parametrize("rational", [False, True])
def test_bspline_surface(rational):
    scene, report, warned = convert(make_face(bspline_surface(rational)))
    assert types(scene) == Counter(bspline=1)
    exact(scene, report, warned)
    face = scene.faces[0]
    assert len(face.patches) == 3 * 2  # split at every knot
    assert any(np.ptp(p.control_points[..., 3]) > 0 for p in face.patches) == rational


def test_bspline_face_with_a_hole():
    face = cq.Face(make_face(bspline_surface(False)))
    holed = face.cut(cq.Solid.makeCylinder(1.0, 10, cq.Vector(5, 3, -5)))
    scene, report, warned = convert(holed)
    assert types(scene) == Counter(bspline=1)
    exact(scene, report, warned)
    assert [l.is_outer for l in scene.faces[0].loops] == [True, False]


def test_rational_bspline_from_nurbs_conversion():
    """BRepBuilderAPI_NurbsConvert turns a holed, filleted part into rational B-spline
    faces (cylinders, tori) with holes."""
    part = cq.Workplane().box(20, 20, 6).faces(">Z").workplane().hole(8).faces(">Z").edges("%CIRCLE").fillet(1.5)
    nurbs = BRepBuilderAPI_NurbsConvert(part.val().wrapped, True).Shape()
    scene, report, warned = convert(nurbs)
    assert set(types(scene)) == {"bspline"}
    exact(scene, report, warned)
    rational = [f for f in scene.faces if any(np.ptp(p.control_points[..., 3]) > 1e-12 for p in f.patches)]
    assert len(rational) >= 2  # the hole's cylinder and the fillet's torus
    assert any(len(f.loops) == 2 for f in scene.faces)


# ---------------------------------------------------------------- approximated

@pytest.mark.parametrize("v_multiplicity", [1], ids=["C1 basis"])
def test_offset_surface_is_approximated_within_its_stated_error(v_multiplicity):
    """An offset of a B-spline has no exact rational form: approximated, the error
    recorded (> 0, within the stated tolerance), one warning naming the face, and the
    measured deviation within the recorded error."""
    surface = Geom_OffsetSurface(bspline_surface(False, v_multiplicity), 0.5)
    scene, report, warned = convert(make_face(surface))
    face, = scene.faces
    assert face.surface_type == "offset"
    tolerance = RELATIVE_APPROXIMATION_TOLERANCE * report.diagonal
    assert 0 < face.conversion_error <= tolerance
    assert len(warned) == 1 and "face 0 (offset" in warned[0]
    # occ_check allows 1.5 x the stated error; the measured deviation should not need it.
    assert report.faces[0].deviation * report.diagonal <= face.conversion_error + EXACT * report.diagonal
