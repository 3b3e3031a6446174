"""Edge visibility where the model places an edge only within its tolerance of its faces
(illustrator.hlr.hidden_at, `leaving`): STEP files put edges up to ~1e-6 of the size
inside or outside their faces. A ray that leaves a visible edge at a shallow angle to
one of its faces then starts inside the solid and crosses that face on its way out; it
must not make the edge hidden (screw.step's slotted head, front and top views: the near
slot wall's edges drawn dashed). Started just outside one face, the ray can enter it and
leave through the other face at once: the edge is still visible (voron0_FS_Hotend_Mount
iso: an outline edge of a curved face dashed along a stretch). A ray entering the face
and going on through the solid still hides the edge.

Known answer: the rim of a cylinder of radius R, capped at z = H. From the rim point
(R, 0, H) the direction e = (cos a, 0, -sin a) goes out through the side at once: the
rim is visible from there. Moved inward by d, the ray crosses the side at t = d / cos a,
leaving the solid. The mirrored direction (-cos a, 0, -sin a) from a point moved
outward by d enters the side: the rim is hidden from there. Toward (-cos a, 0, sin a)
the rim is visible (the top faces the eye, the side turns away: the rim is the outline);
from the rim point moved outward by d and down by d that ray enters the side at
t = d / cos a and leaves through the top at t = d / sin a."""

from __future__ import annotations

import math

import cadquery as cq
import numpy as np
import pytest

import importers
from illustrator import hlr
from illustrator.view import View

R, H = 5.0, 10.0
ANGLE = math.radians(10.0)


NO_OWN_FACE = np.array([-1])  # the rim point is on no face of its own (not a silhouette)
NO_EDGE_FACES = np.array([[-1, -1]])

@pytest.fixture(scope="module")
def cylinder():
    scene = importers.load(cq.Workplane().cylinder(2 * H, R).val())
    side = [i for i, f in enumerate(scene.faces) if f.surface_type == "cylinder"]
    assert len(side) == 1
    top = [i for i, f in enumerate(scene.faces) if f.surface_type == "plane"
           and scene.faces[i].patches[0].control_points[..., 2].min() > 0]
    return scene, side[0], top[0]


def _view_toward(eye_direction) -> View:
    """The view whose rays toward the eye run along eye_direction."""
    return View.orthographic(-np.asarray(eye_direction), up=(0.0, 1.0, 0.0))


@pytest.mark.parametrize("offset", [2e-6, 1e-5, 1e-4])  # fractions of the diagonal
def test_rim_point_inside_its_side_face_is_visible(cylinder, offset):
    scene, side, top = cylinder
    diagonal = scene.diagonal()
    d = offset * diagonal
    point = np.array([[R - d, 0.0, H - d]])
    view = _view_toward([math.cos(ANGLE), 0.0, -math.sin(ANGLE)])
    # The ray meets the side it lies on, leaving it, just past the start.
    hits = scene.intersect(point, -view.direction[None], t_min=hlr.SELF_HIT_TOLERANCE * diagonal)
    assert hits.hit[0] and hits.face[0] == side
    assert hits.t[0] < hlr.OWN_FACE_DISTANCE * diagonal
    assert not hlr.hidden_at(scene, view, point, NO_OWN_FACE, diagonal, np.array([[side, top]]))[0]
    # Not a face of this edge: a point inside another solid is hidden.
    assert hlr.hidden_at(scene, view, point, NO_OWN_FACE, diagonal, NO_EDGE_FACES)[0]


@pytest.mark.parametrize("offset", [2e-6, 1e-5, 1e-4])
def test_rim_point_whose_ray_enters_its_side_face_is_hidden(cylinder, offset):
    scene, side, top = cylinder
    diagonal = scene.diagonal()
    d = offset * diagonal
    point = np.array([[R + d, 0.0, H - d]])
    view = _view_toward([-math.cos(ANGLE), 0.0, -math.sin(ANGLE)])
    assert hlr.hidden_at(scene, view, point, NO_OWN_FACE, diagonal, np.array([[side, top]]))[0]


@pytest.mark.parametrize("offset", [1e-6, 2e-6, 5e-6])  # within the model tolerances STEP files have
def test_rim_point_outside_its_side_face_whose_ray_leaves_through_the_top_is_visible(cylinder, offset):
    scene, side, top = cylinder
    diagonal = scene.diagonal()
    d = offset * diagonal
    point = np.array([[R + d, 0.0, H - d]])
    view = _view_toward([-math.cos(ANGLE), 0.0, math.sin(ANGLE)])
    # The first hit enters the side just past the start.
    hits = scene.intersect(point, -view.direction[None], t_min=hlr.SELF_HIT_TOLERANCE * diagonal)
    assert hits.hit[0] and hits.face[0] == side
    assert hits.normal[0] @ -view.direction < 0
    assert not hlr.hidden_at(scene, view, point, NO_OWN_FACE, diagonal, np.array([[side, top]]))[0]
    # Not a face of this edge: the ray enters a solid and is hidden.
    assert hlr.hidden_at(scene, view, point, NO_OWN_FACE, diagonal, NO_EDGE_FACES)[0]
