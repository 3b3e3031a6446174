"""Faces that are planes, cylinders, cones, spheres and tori are met in closed form
(illustrator/kernel/quadric.hpp); their patches are the exact conversion of the same
surfaces, so clipping those patches is an independent answer to the same query. The two
must agree ray for ray: the same first face, t within 1e-12 of the model size, the same
face parameters and normal. Rays: random ones through the model's box, and the hard
places of each surface: through the poles of a sphere and the apex of a cone (where the
angle is undefined), along a cylinder's axis and a cone's generators, tangent to a
cylinder, in a plane face, through a torus's outer equator (its roots' interval ends
there), in its equatorial plane (four roots) and through its hole, and through the
seams where a surface's patches meet."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import importers
from conftest import SHARED_DATA

cq = pytest.importorskip("cadquery")

T_TOL = 1e-12  # of the model's diagonal
UV_TOL = 1e-9  # face parameters: radians or model units over the diagonal
# At a pole or apex both take the normal as the limit from kPoleStep (1e-7) inside
# the patch, at points that differ by rounding: agreement to ~1e-7 there.
NORMAL_TOL = 1e-6
RANDOM_RAYS = 50_000
# Grazing rays, 1e-9 R inside a cylinder: their two roots, 2 sqrt(2e-9) R apart, move by
# ~1e4 times the rounding of the ray's start (dt/dr = r / sqrt(R^2 - r^2)).
GRAZING_T_TOL = 1e-10  # of the diagonal


def cone():
    return cq.Solid.makeCone(6, 0, 10)  # apex at (0, 0, 10)


SOLIDS = {
    "sphere": lambda: cq.Workplane().sphere(10).val(),
    "cylinder": lambda: cq.Workplane().cylinder(20, 5).val(),
    "cone": cone,
    "frustum": lambda: cq.Solid.makeCone(6, 2, 10),
    "box_with_hole": lambda: cq.Workplane().box(20, 14, 10).faces(">Z").workplane().hole(6).val(),
    "torus": lambda: cq.Solid.makeTorus(10, 3),
    "filleted_cylinder": lambda: cq.Workplane().cylinder(20, 8).edges().fillet(2).val(),
}


def clipped(scene):
    """The same scene with its quadrics forgotten: every face met by clipping."""
    plain = copy.copy(scene)
    plain.faces = [copy.copy(f) for f in scene.faces]
    for f in plain.faces:
        f.quadric = None
    plain._ray_scene = None
    return plain


def assert_same_hits(scene, o, d, t_min=0.0, singular=()):
    """`singular`: points where the surface has no normal (a cone's apex): hits there
    are compared by t only."""
    ours, reference = scene.intersect(o, d, t_min), clipped(scene).intersect(o, d, t_min)
    diag = scene.diagonal()
    differ = ours.hit != reference.hit
    assert not differ.any(), f"{np.count_nonzero(differ)} of {len(o)} rays hit by one only"
    hit = ours.hit & reference.hit
    scale = np.linalg.norm(d[hit], axis=1) / diag
    assert np.all(np.abs(ours.t[hit] - reference.t[hit]) * scale <= T_TOL)
    # Where both faces of an edge are met at one t (a tie), either may come first.
    # (t agrees on all hits, so a different face is one met at the same point.)
    tie = ours.face != reference.face
    hit = hit & ~tie
    points = o + np.where(hit, ours.t, 0.0)[:, None] * d
    for p in singular:
        hit &= ~(np.linalg.norm(points - p, axis=1) <= 1e-9 * diag)
    # u is an angle on round faces; at a pole any u names the point: compare points' normals.
    assert np.all(np.abs(ours.normal[hit] - reference.normal[hit]) <= NORMAL_TOL)
    off_pole = hit & (np.abs(np.abs(ours.v) - np.pi / 2) > 1e-6)
    du = np.abs(ours.u - reference.u)[off_pole]
    du = np.minimum(du, np.abs(du - 2 * np.pi))
    assert np.all(du <= UV_TOL * max(1.0, diag))
    # A torus's v is an angle too: at its seam v = 0 and 2 pi name one point.
    dv = np.abs(ours.v - reference.v)[hit]
    dv = np.minimum(dv, np.abs(dv - 2 * np.pi))
    assert np.all(dv <= UV_TOL * max(1.0, diag))
    return ours


@pytest.mark.parametrize("name", sorted(SOLIDS))
def test_random_rays_agree_with_clipping(name):
    scene = importers.load(SOLIDS[name]())
    assert all(f.quadric is not None for f in scene.faces)
    rng = np.random.default_rng(7)
    lo, hi = scene.bounding_box()
    o = lo + (hi - lo) * rng.uniform(-0.3, 1.3, (RANDOM_RAYS, 3))
    d = rng.normal(size=(RANDOM_RAYS, 3))
    hits = assert_same_hits(scene, o, d)
    assert hits.hit.mean() > 0.1  # the rays meet the model


def _towards(points, rng, n_dirs=64):
    o = np.repeat(points, n_dirs, axis=0)
    d = rng.normal(size=o.shape)
    return o - 30.0 * d / np.linalg.norm(d, axis=1, keepdims=True), d


def test_hard_places_agree_with_clipping():
    rng = np.random.default_rng(11)
    sphere = importers.load(SOLIDS["sphere"]())
    o, d = _towards(np.array([[0, 0, 10.0], [0, 0, -10.0], [10.0, 0, 0], [0, 10.0, 0]]), rng)
    assert_same_hits(sphere, o, d)  # poles, and the seam at u = 0 and a patch side

    apex = importers.load(cone())
    o, d = _towards(np.array([[0, 0, 10.0], [6.0, 0, 0]]), rng)
    assert_same_hits(apex, o, d, singular=[(0, 0, 10.0)])
    # Along generators of the cone (a = 0 in the quadratic: one root).
    base = np.array([[6 * np.cos(a), 6 * np.sin(a), 0.0] for a in rng.uniform(0, 2 * np.pi, 200)])
    g = np.array([0, 0, 10.0]) - base
    assert_same_hits(apex, base - 0.5 * g, g + 1e-3 * rng.normal(size=g.shape), singular=[(0, 0, 10.0)])

    # Along the cone's axis and within 1e-12 and 1e-9 of it: the quadratic's point
    # nearest the axis runs off to infinity there (kicad_Hammond front: its cones, seen
    # along their axes, were missed).
    a, r = rng.uniform(0, 2 * np.pi, 300), 5.5 * np.sqrt(rng.uniform(0, 1, 300))
    o = np.c_[r * np.cos(a), r * np.sin(a), np.full(300, -30.0)]
    for tilt in (0.0, 1e-12, 1e-9):
        d = np.tile([tilt, 0.0, 1.0], (300, 1))
        hits = assert_same_hits(apex, o, d, singular=[(0, 0, 10.0)])
        assert hits.hit.all()

    cylinder = importers.load(SOLIDS["cylinder"]())
    # Along the axis: parallel to the side, through the caps.
    a, r = rng.uniform(0, 2 * np.pi, 500), 4.9 * np.sqrt(rng.uniform(0, 1, 500))
    o = np.c_[r * np.cos(a), r * np.sin(a), np.full(500, -30.0)]
    hits = assert_same_hits(cylinder, o, np.tile([0, 0, 1.0], (500, 1)))
    assert hits.hit.all()
    # Tangent to the side, and 1e-9 R inside and outside it. Clipping answers a ray this
    # close to tangent with the centre of its last region (its t known to the region's
    # size); the closed form against the exact roots 20 -/+ sqrt(R^2 - r^2) instead.
    for r in (5.0, 5.0 * (1 - 1e-9), 5.0 * (1 + 1e-9)):
        a = rng.uniform(0, 2 * np.pi, 300)
        p = np.c_[r * np.cos(a), r * np.sin(a), rng.uniform(-8, 8, 300)]
        tangent = np.c_[-np.sin(a), np.cos(a), np.zeros(300)]
        hits = cylinder.intersect(p - 20 * tangent, tangent)
        if r < 5.0:
            exact = 20.0 - np.sqrt(25.0 - r * r)
            assert hits.hit.all()
            assert np.all(np.abs(hits.t - exact) <= GRAZING_T_TOL * cylinder.diagonal())
        elif r > 5.0:
            assert not hits.hit.any()
        else:  # the tangent point, or a clean miss
            assert np.all(np.abs(hits.t[hits.hit] - 20.0) <= 1e-6)

    box = importers.load(SOLIDS["box_with_hole"]())
    # In the top plane face, just above and just below it; parallel to it.
    for z in (5.0, 5.0 + 1e-9, 5.0 - 1e-9):
        o = np.c_[np.full(300, -30.0), rng.uniform(-6, 6, 300), np.full(300, z)]
        assert_same_hits(box, o, np.tile([1.0, 0.05, 0.0], (300, 1)))


def test_torus_hard_places_agree_with_clipping():
    rng = np.random.default_rng(13)
    torus = importers.load(SOLIDS["torus"]())  # R = 10, r = 3 about the z axis
    # Through points of the outer equator, |P| = R + r: the largest distance from the
    # centre, where the quartic's root interval ends.
    a = rng.uniform(0, 2 * np.pi, 40)
    o, d = _towards(np.c_[13.0 * np.cos(a), 13.0 * np.sin(a), np.zeros(40)], rng)
    assert_same_hits(torus, o, d)
    # In the equatorial plane through the centre: four roots, at 30 -/+ 13 and 30 -/+ 7
    # (each on the seam between two patches, which both report it, as clipping does).
    a = rng.uniform(0, 2 * np.pi, 300)
    d = np.c_[np.cos(a), np.sin(a), np.zeros(300)]
    hits = assert_same_hits(torus, -30.0 * d, d)
    assert hits.hit.all() and np.all(np.abs(hits.t - 17.0) <= 1e-12 * torus.diagonal())
    every = torus.intersect_all(-30.0 * d, d)
    for k in range(len(d)):
        t = np.unique(np.round(every.t[every.offsets[k]:every.offsets[k + 1]], 9))
        np.testing.assert_allclose(t, [17.0, 23.0, 37.0, 43.0], atol=1e-12 * torus.diagonal())
    # Along the axis, through the hole: nothing; parallel to it through the tube: the
    # tube's two sides.
    o = np.c_[rng.uniform(-6.9, 6.9, (300, 2)) / np.sqrt(2), np.full(300, -30.0)]
    hits = assert_same_hits(torus, o, np.tile([0, 0, 1.0], (300, 1)))
    assert not hits.hit.any()
    # In the plane tangent to the top circle (z = r), the patches' side v = pi/2: the
    # ray touches the torus where it crosses that circle, a double root placed only to
    # about sqrt(eps), on the side of two patches.
    y0 = rng.uniform(-9.5, 9.5, 300)
    o = np.c_[np.full(300, -30.0), y0, np.full(300, 3.0)]
    # Both answers lie within that of the exact touch (not within T_TOL of each other).
    d = np.tile([1.0, 0, 0], (300, 1))
    for hits in (torus.intersect(o, d), clipped(torus).intersect(o, d)):
        assert hits.hit.all()
        assert np.allclose(hits.t, 30.0 - np.sqrt(100.0 - y0**2), atol=1e-6 * torus.diagonal())
    rho = rng.uniform(7.1, 12.9, 300)
    o = np.c_[rho * np.cos(a), rho * np.sin(a), np.full(300, -30.0)]
    hits = assert_same_hits(torus, o, np.tile([0, 0, 1.0], (300, 1)))
    assert hits.hit.all()
    assert np.allclose(hits.t, 30.0 - np.sqrt(9.0 - (rho - 10.0) ** 2), atol=1e-12 * torus.diagonal())


def test_sphere_tangents_on_its_patch_seams():
    """A whole sphere is one primitive whose hits are placed on its patches by their face
    parameters (RayScene::group_whole_faces): rays tangent to it where patches meet (the
    meridians u = k pi / 2 and the equator), and 1e-9 R inside, hit it at the exact
    roots, on a patch whose parameters hold the hit's, with the radial normal; 1e-9 R
    outside they miss."""
    rng = np.random.default_rng(17)
    sphere = importers.load(SOLIDS["sphere"]())  # R = 10 at the origin
    seams = [(k * np.pi / 2, lat) for k in range(4) for lat in rng.uniform(-1.4, 1.4, 20)]
    seams += [(lon, 0.0) for lon in rng.uniform(0, 2 * np.pi, 20)]
    u, v = np.array(seams).T
    radial = np.c_[np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v)]
    # Along the seam and across it, and between the two.
    along = np.c_[-np.sin(v) * np.cos(u), -np.sin(v) * np.sin(u), np.cos(v)]
    across = np.cross(radial, along)
    patches = [p for f in sphere.faces for p in f.patches]
    for w in (0.0, 0.5, 1.0):
        tangent = np.cos(w * np.pi / 2) * along + np.sin(w * np.pi / 2) * across
        for r in (10.0, 10.0 * (1 - 1e-9), 10.0 * (1 + 1e-9)):
            p = r * radial
            hits = sphere.intersect(p - 20 * tangent, tangent)
            if r > 10.0:
                assert not hits.hit.any()
                continue
            if r == 10.0:  # the tangent point, or a clean miss
                assert np.all(np.abs(hits.t[hits.hit] - 20.0) <= 1e-6)
                continue
            assert hits.hit.all()
            exact = 20.0 - np.sqrt(100.0 - r * r)
            assert np.all(np.abs(hits.t - exact) <= GRAZING_T_TOL * sphere.diagonal())
            points = p - 20 * tangent + hits.t[:, None] * tangent
            assert np.allclose(hits.normal, points / 10.0, atol=1e-9)
            for k in range(len(points)):
                patch = patches[hits.patch[k]]
                lo_u, hi_u = sorted((patch.u_map.lo, patch.u_map.hi))
                lo_v, hi_v = sorted((patch.v_map.lo, patch.v_map.hi))
                assert lo_u - 1e-9 <= hits.u[k] <= hi_u + 1e-9
                assert lo_v - 1e-9 <= hits.v[k] <= hi_v + 1e-9


def test_rays_starting_on_quadric_faces_skip_their_start():
    scene = importers.load(SOLIDS["sphere"]())
    rng = np.random.default_rng(3)
    p = rng.normal(size=(2000, 3))
    p = 10.0 * p / np.linalg.norm(p, axis=1, keepdims=True)
    d = -p + 3.0 * rng.normal(size=p.shape)
    inward = np.einsum("ij,ij->i", d, p) < 0
    hits = assert_same_hits(scene, p[inward], d[inward], t_min=1e-9 * scene.diagonal())
    # Every inward ray from the surface leaves the sphere once more, far from its start.
    assert hits.hit.all() and np.all(hits.t * np.linalg.norm(d[inward], axis=1) > 1e-6)


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("name", ["revolved_sphere.step", "conical-surface.step", "io1-cm-214.stp",
                                  "screw.step", "face_recognition_sample_part.stp",
                                  "nist_ftc_11_asme1_ap242-e2.stp"])
def test_shared_files_agree_with_clipping(name):
    scene = importers.load(SHARED_DATA / "step" / name)
    assert any(f.quadric is not None for f in scene.faces)
    rng = np.random.default_rng(5)
    lo, hi = scene.bounding_box()
    o = lo + (hi - lo) * rng.uniform(-0.3, 1.3, (RANDOM_RAYS, 3))
    assert_same_hits(scene, o, rng.normal(size=(RANDOM_RAYS, 3)))


@pytest.mark.requires_shared_data
def test_touches_on_a_patch_side_of_tori_are_found():
    """nist_ftc_10's fillet tori (R = 7, r = 1, axis -z) have patches whose v ends
    2.4e-11 short of pi/2, the top circle. A ray in the plane tangent to that circle
    touches each torus where it crosses the circle: the touch, placed to about sqrt(eps),
    falls just beyond the patch's side and must still be taken (a first version dropped
    it: 419 of 56535 visibility samples of the right view differed from clipping)."""
    scene = importers.load(SHARED_DATA / "step" / "nist_ftc_10_asme1_ap242-e2.stp")
    o, d = np.array([[-60.0, 28.95561917, -37.5]]), np.array([[1.0, 0.0, 0.0]])
    ours, reference = scene.intersect_all(o, d), clipped(scene).intersect_all(o, d)
    assert ours.face.tolist() == reference.face.tolist() and len(ours.face) == 8
    assert np.allclose(ours.t, reference.t, atol=1e-6 * scene.diagonal())


def test_quadric_unfaithful_to_its_patches_is_not_used():
    """Patches moved after import (as tests/plate_scenes.py moves a sphere) leave their
    face's quadric behind: the kernel then clips them (its answer is theirs)."""
    from illustrator.rays import ray_scene

    scene = importers.load(SOLIDS["sphere"]())
    moved = copy.deepcopy(scene)
    assert ray_scene(scene).quadric_face_count == 1
    for patch in moved.faces[0].patches:
        patch.control_points[..., 2] += 3.0 * patch.control_points[..., 3]
    assert ray_scene(moved).quadric_face_count == 0
    hit = moved.intersect(np.array([[0.0, 0.0, 30.0]]), np.array([[0.0, 0.0, -1.0]]))
    assert abs(hit.t[0] - 17.0) < 1e-12


def test_unusable_quadric_is_refused():
    scene = importers.load(SOLIDS["cylinder"]())
    bad = copy.copy(scene)
    bad.faces = [copy.copy(f) for f in scene.faces]
    side = next(f for f in bad.faces if f.quadric.kind == "cylinder")
    side.quadric = type(side.quadric)("cylinder", side.quadric.frame, radius=-1.0)
    bad._ray_scene = None
    with pytest.raises(ValueError, match="unusable surface frame"):
        bad.intersect(np.zeros((1, 3)), np.ones((1, 3)))


def _mp_face_parameters(mp, quadric, p):
    """(u, v, u_defined) of point p on the quadric by OpenCASCADE's parametrisation (see
    Quadric), in mpmath: the oracle for the kernel's face parameters. u_defined is False
    at a pole (the sphere's, the cone's apex), where every u names the point."""
    frame = [[mp.mpf(float(x)) for x in row] for row in quadric.frame]
    w = [p[i] - frame[0][i] for i in range(3)]
    a, b, c = (sum(w[i] * frame[k][i] for i in range(3)) for k in (1, 2, 3))
    rho = mp.sqrt(a * a + b * b)
    if quadric.kind == "plane":
        return a, b, True
    if quadric.kind == "cylinder":
        return mp.atan2(b, a), c, True
    if quadric.kind == "cone":
        v = c / mp.cos(quadric.semi_angle)
        sign = -1 if quadric.radius + v * mp.sin(quadric.semi_angle) < 0 else 1
        return mp.atan2(sign * b, sign * a), v, rho > mp.mpf(1e-9) * quadric.radius
    if quadric.kind == "sphere":
        return mp.atan2(b, a), mp.atan2(c, rho), rho > mp.mpf(1e-6) * quadric.radius
    return mp.atan2(b, a), mp.atan2(c, rho - quadric.radius), True  # torus


@pytest.mark.parametrize("name", ["sphere", "cylinder", "cone", "frustum", "torus"])
def test_face_parameters_match_mpmath(name):
    """Closed-form hits take their face parameters from the roots' patch parameters
    through the half-angle maps (ParameterMap::to_owner, its polynomial atan; to_piece_of
    _angle, the coordinates' vector lengths): they must be the parameters of the hit
    points by mpmath, to rounding (the point's own rounding, a few 1e-16 of the model,
    moves them by as many radians or model units)."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 30
    scene = importers.load(SOLIDS[name]())
    lo, hi = scene.bounding_box()
    size = float(np.linalg.norm(hi - lo))
    rng = np.random.default_rng(23)
    n = 3000
    target = rng.uniform(lo, hi, (n, 3))
    d = rng.normal(size=(n, 3))
    o = target - 2.0 * size * d / np.linalg.norm(d, axis=1, keepdims=True)
    hits = scene.intersect(o, d)
    kinds = {scene.faces[f].quadric.kind for f in hits.face[hits.hit]}
    assert kinds - {"plane"}, "no hit on the curved face"
    worst = 0.0
    for k in np.flatnonzero(hits.hit):
        quadric = scene.faces[hits.face[k]].quadric
        p = [mp.mpf(float(o[k, i])) + mp.mpf(float(hits.t[k])) * mp.mpf(float(d[k, i])) for i in range(3)]
        u, v, u_defined = _mp_face_parameters(mp, quadric, p)
        du = abs(float(hits.u[k] - u))
        if quadric.kind != "plane":  # an angle: the same one a turn apart
            du = abs(du - 2 * np.pi * round(du / (2 * np.pi)))
        dv = abs(float(hits.v[k] - v))
        if quadric.kind in ("sphere", "torus"):
            dv = abs(dv - 2 * np.pi * round(dv / (2 * np.pi)))
        else:  # a length
            dv /= size
        if quadric.kind == "plane":
            du /= size
        worst = max(worst, dv, du if u_defined else 0.0)
    assert worst <= 1e-14
