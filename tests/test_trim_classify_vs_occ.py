"""The trim test (kernel trim.hpp: the winding number of a face's loops around a point of
its parameter space, by crossings of a test line; straight and conic segments crossed
in closed form, others by Bezier clipping) against OpenCASCADE's own 2D classifier
(BRepTopAdaptor_FClass2d) on the faces of real parts: random points of each trimmed
face's parameter box, and points on the rows through the loops' vertices and through
the tops and bottoms of their circles (a test line through a vertex, or tangent to a
hole, is where a crossing count goes wrong first). Points OCC calls ON, or within
BOUNDARY of a loop, are left out: both sides are right there."""

from __future__ import annotations

import numpy as np
import pytest
from OCP.BRepTools import BRepTools
from OCP.BRepTopAdaptor import BRepTopAdaptor_FClass2d
from OCP.gp import gp_Pnt2d
from OCP.TopAbs import TopAbs_IN, TopAbs_ON

from conftest import SHARED_DATA

cq = pytest.importorskip("cadquery")
rc = pytest.importorskip("illustrator.bench.ray_checks")

from illustrator.rays import needs_trimming, ray_scene  # noqa: E402

POINTS_PER_FACE = 400
BOUNDARY = 1e-7  # of the face's parameter box size
EPS = 1e-12      # our own boundary allowance, far below BOUNDARY


def plate_with_holes():
    return (cq.Workplane().box(40, 30, 5).faces(">Z").workplane()
            .rarray(12, 10, 3, 2).hole(4).edges("|Z").fillet(1.5).val())


def loop_rows(face) -> np.ndarray:
    """v of every loop vertex, and of the top and bottom of each conic segment's hull
    (the rows a test line is tangent to a hole along, or passes a vertex on)."""
    rows = []
    for loop in face.loops:
        for seg in loop.segments:
            p = seg.control_points[:, :2] / seg.control_points[:, 2:]
            rows.extend([p[0, 1], p[-1, 1]])
            if seg.degree == 2:
                t = np.linspace(0, 1, 2001)
                w = seg.control_points[:, 2]
                b = np.stack([(1 - t) ** 2, 2 * t * (1 - t), t ** 2])
                v = (b.T @ seg.control_points[:, 1]) / (b.T @ w)
                rows.extend([v.min(), v.max()])
    return np.array(rows)


def check_model(model, rng):
    scene, rs = model.scene, ray_scene(model.scene)
    checked = 0
    for index, face in enumerate(scene.faces):
        if not needs_trimming(face):
            continue
        occ_face = model.faces[index]
        u0, u1, v0, v1 = BRepTools.UVBounds_s(occ_face)
        size = max(u1 - u0, v1 - v0)
        classifier = BRepTopAdaptor_FClass2d(occ_face, BOUNDARY * size)
        u = rng.uniform(u0, u1, POINTS_PER_FACE)
        rows = loop_rows(face)
        v = np.concatenate([rng.uniform(v0, v1, POINTS_PER_FACE // 2),
                            rng.choice(rows, POINTS_PER_FACE - POINTS_PER_FACE // 2)])
        states = [classifier.Perform(gp_Pnt2d(a, b)) for a, b in zip(u, v)]
        keep = np.array([s != TopAbs_ON for s in states])
        occ_in = np.array([s == TopAbs_IN for s in states])
        ours = rs.inside(np.full(len(u), index, dtype=np.int32), u, v, np.full(len(u), EPS),
                         np.full(len(u), EPS)).astype(bool)
        wrong = np.flatnonzero(keep & (ours != occ_in))
        assert not len(wrong), (f"face {index}: {len(wrong)} of {keep.sum()} points classified "
                                f"unlike OCC, e.g. (u, v) = {u[wrong[0]]!r}, {v[wrong[0]]!r}: "
                                f"ours {'in' if ours[wrong[0]] else 'out'}")
        checked += int(keep.sum())
    return checked


def test_plate_with_holes_classifies_like_occ():
    assert check_model(rc.occ_model(plate_with_holes()), np.random.default_rng(2)) > 500


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("name", ["io1-ug-214.stp", "face_recognition_sample_part.stp", "io1-cm-214.stp",
                                  "nist_ctc_01_asme1_ap242-e1.stp",
                                  # degree-8 trims: a thread's helix on B-spline faces
                                  "M6-1x12-countersunk-screw.step"])
def test_shared_faces_classify_like_occ(name):
    assert check_model(rc.occ_model(SHARED_DATA / "step" / name), np.random.default_rng(4)) > 1000


def test_near_a_hole_by_distance_not_along_an_axis():
    """A point within eps of a hole's circle is near it at every angle, also at 45
    degrees to the parameter axes, where it lies sqrt(2) eps from the circle along
    both test lines; one 1.5 eps away is not near at any angle."""
    model = rc.occ_model(cq.Workplane().box(40, 30, 5).faces(">Z").workplane().hole(4).val())
    rs = ray_scene(model.scene)
    index, face = next((i, f) for i, f in enumerate(model.scene.faces)
                       if f.surface_type == "plane" and any(not l.is_outer for l in f.loops))
    hole = next(l for l in face.loops if not l.is_outer)
    t = np.linspace(0, 1, 4001)[:, None]
    ring = np.concatenate([(((1 - t) ** 2 * s.control_points[0] + 2 * t * (1 - t) * s.control_points[1]
                             + t ** 2 * s.control_points[2])) for s in hole.segments])
    ring = ring[:, :2] / ring[:, 2:]
    centre = 0.5 * (ring.min(axis=0) + ring.max(axis=0))
    radius = np.hypot(*(ring - centre).T).mean()
    eps = 1e-4 * radius
    angles = np.radians(np.arange(0.0, 360.0, 7.5))
    for offset, near in ((0.9 * eps, True), (1.5 * eps, False)):
        r = radius - offset  # inside the hole: off the face
        u, v = centre[0] + r * np.cos(angles), centre[1] + r * np.sin(angles)
        n = len(u)
        ours = rs.inside(np.full(n, index, dtype=np.int32), u, v, np.full(n, eps), np.full(n, eps)).astype(bool)
        wrong = np.degrees(angles[ours != near])
        assert not len(wrong), f"{offset / eps} eps inside the hole: {'not ' if near else ''}near at {wrong} degrees"


def test_a_gap_between_trims_is_bridged_not_bent():
    """Trims that do not meet (a source's pcurves up to its tolerance apart) are closed by
    a line across the gap: the trims stay as given. Moving the next trim's start onto
    the gap's other side bends it, and a point between the trim and the bend changes
    sides (Gemini's plane 40: a hit 1.3e-3 inside the face, by a hole whose trims lie
    1.6e-3 apart, fell into the hole)."""
    model = rc.occ_model(cq.Workplane().box(40, 30, 5).faces(">Z").workplane().hole(4).val())
    index, face = next((i, f) for i, f in enumerate(model.scene.faces)
                       if f.surface_type == "plane" and any(not l.is_outer for l in f.loops))
    hole = next(l for l in face.loops if not l.is_outer)
    arc = hole.segments[0]
    at = lambda p, s: ((1 - s) ** 2 * p[0] + 2 * s * (1 - s) * p[1] + s ** 2 * p[2])  # noqa: E731
    ends = [at(arc.control_points, s) for s in (0.0, 0.5, 1.0)]
    ends = [e[:2] / e[2] for e in ends]
    chord_normal = np.array([ends[2][1] - ends[0][1], ends[0][0] - ends[2][0]])
    # Away from the hole's centre, which lies opposite the arc's middle across its chord.
    outward = chord_normal * np.sign(chord_normal @ (ends[1] - 0.5 * (ends[0] + ends[2])))
    outward /= np.linalg.norm(outward)
    gap = 0.05 * np.linalg.norm(ends[2] - ends[0])
    points = arc.control_points.copy()
    points[:, :2] += gap * outward * points[:, 2:]
    arc.control_points = points  # the arc moved outward: a gap at both of its ends
    rs = ray_scene(model.scene)
    # Halfway between the arc as it was and as it is, near the arc's start: in the hole
    # as given, on the face past a start bent back across the gap.
    p = at(points, 0.15)
    p = p[:2] / p[2] - 0.5 * gap * outward
    inside = rs.inside(np.array([index], dtype=np.int32), p[:1], p[1:], np.array([EPS]), np.array([EPS]))
    assert not inside[0], f"{p} is in the hole between the moved arc and its old place"
