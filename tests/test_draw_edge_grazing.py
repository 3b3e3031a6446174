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
t = d / cos a and leaves through the top at t = d / sin a.

Files that state a coarser tolerance for their edges place them that much off their
faces (voronhw_Daylight_Brackets_2020: a blend's edge 2e-3 off its cylinder, within
its stated 5.6e-3): the same ray, from a point moved out by more than EDGE_GAP but
within the model's tolerance, still sees the rim. A ray lying in one of the edge's
faces (the face seen edge-on) meets it anywhere along the way, tangent, within the
face's tolerance of its plane: not in front of the edge either."""

from __future__ import annotations

import math

import cadquery as cq
import numpy as np
import pytest
from OCP.ShapeFix import ShapeFix_ShapeTolerance
from OCP.TopAbs import TopAbs_EDGE

import importers
from conftest import SHARED_DATA, SKIP_REASON
from illustrator import hlr
from illustrator.lines import EDGE, Lines
from illustrator.view import View

R, H = 5.0, 10.0
ANGLE = math.radians(10.0)


NO_OWN_FACE = np.array([-1])  # the rim point is on no face of its own (not a silhouette)
NO_EDGE_FACES = np.array([[-1, -1]])

# The tolerance a looser file states for its edges (fraction of the diagonal), above
# EDGE_GAP, and an offset of the rim point between the two.
STATED_TOLERANCE = 2e-4
LOOSE_OFFSET = 1e-4


def _cylinder_scene(stated_tolerance: float | None = None):
    shape = cq.Workplane().cylinder(2 * H, R).val()
    if stated_tolerance is not None:
        diagonal = math.hypot(2 * R, 2 * R, 2 * H)
        ShapeFix_ShapeTolerance().SetTolerance(shape.wrapped, stated_tolerance * diagonal, TopAbs_EDGE)
    scene = importers.load(shape)
    side = [i for i, f in enumerate(scene.faces) if f.surface_type == "cylinder"]
    assert len(side) == 1
    top = [i for i, f in enumerate(scene.faces) if f.surface_type == "plane"
           and scene.faces[i].patches[0].control_points[..., 2].min() > 0]
    return scene, side[0], top[0]


@pytest.fixture(scope="module")
def cylinder():
    return _cylinder_scene()


@pytest.fixture(scope="module")
def loose_cylinder():
    scene, side, top = _cylinder_scene(STATED_TOLERANCE)
    assert scene.faces[side].tolerance == pytest.approx(STATED_TOLERANCE * scene.diagonal())
    return scene, side, top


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


def test_rim_point_outside_by_the_stated_tolerance_whose_ray_leaves_through_the_top_is_visible(
        cylinder, loose_cylinder):
    view = _view_toward([-math.cos(ANGLE), 0.0, math.sin(ANGLE)])
    for (scene, side, top), visible in ((loose_cylinder, True), (cylinder, False)):
        diagonal = scene.diagonal()
        d = LOOSE_OFFSET * diagonal
        assert d > hlr.EDGE_GAP * diagonal
        point = np.array([[R + d, 0.0, H - d]])
        hits = scene.intersect(point, -view.direction[None], t_min=hlr.SELF_HIT_TOLERANCE * diagonal)
        assert hits.hit[0] and hits.face[0] == side and hits.normal[0] @ -view.direction < 0
        # Where the file says its edges lie within 1e-7 of the faces, a point this far out
        # is not the rim: the side it enters hides it.
        hidden = hlr.hidden_at(scene, view, point, NO_OWN_FACE, diagonal, np.array([[side, top]]))[0]
        assert hidden != visible


def test_rim_point_outside_by_the_stated_tolerance_whose_ray_enters_the_solid_is_hidden(loose_cylinder):
    scene, side, top = loose_cylinder
    diagonal = scene.diagonal()
    d = LOOSE_OFFSET * diagonal
    point = np.array([[R + d, 0.0, H - d]])
    view = _view_toward([-math.cos(ANGLE), 0.0, -math.sin(ANGLE)])
    assert hlr.hidden_at(scene, view, point, NO_OWN_FACE, diagonal, np.array([[side, top]]))[0]


# Edges of shared files, by their faces (indices in the converted scene), whose rays were
# taken for hidden. voronhw_Daylight_Brackets_2020.step, body 3: a hole of radius 3 whose
# wall (cylinder 902) meets a B-spline entry blend (901) along an edge its file places
# 2e-3 off the cylinder (stated tolerance 5.6e-3), and a flat bottom (plane 903). Front
# and iso: rays from the blend edge entered the cylinder 2e-3 (measured from it) behind
# their start, and a stretch was dashed. Top (along the hole's axis): rays from the
# bottom rim run along the wall, which the intersector met 4.3 up, tangent.
# voron0_FS_Hotend_Mount_Drop_Effect_XG.step: an edge between two B-splines (166, 167)
# flush with plane 140 (tolerance 6.8e-3), which the ray leaving them at its start
# met again 6e-5 to 7e-5 on, within the two faces' tolerances: the same crossing, which
# the any-hit query took for a face in front.
DATA_EDGES = {
    ("voronhw_Daylight_Brackets_2020.step", "front"): (901, 902),
    ("voronhw_Daylight_Brackets_2020.step", "iso"): (901, 902),
    ("voronhw_Daylight_Brackets_2020.step", "top"): (902, 903),
    ("voron0_FS_Hotend_Mount_Drop_Effect_XG.step", "right"): (166, 167),
}
EDGE_SAMPLES = 200  # points along the edge
MIN_CHECKED = 40  # of them where OCC's rays meet nothing: the test must check that many


@pytest.fixture(scope="module")
def data_scenes():
    """(scene, OCC rays) of each shared file, loaded once."""
    if not SHARED_DATA.is_dir():
        pytest.skip(SKIP_REASON)
    from importers.occ_files import read_step
    from importers.occ_shapes import scene_from_parts
    from occ_rays import OccRays, compound

    loaded = {}

    def of(name):
        if name not in loaded:
            parts = read_step(SHARED_DATA / "step" / name)
            loaded[name] = scene_from_parts(parts), OccRays(compound([p.shape for p in parts]))
        return loaded[name]
    return of


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("name,view_name", list(DATA_EDGES))
def test_edge_points_whose_occ_rays_meet_nothing_are_visible(data_scenes, name, view_name):
    """Wherever OCC's intersector, from a point of the edge toward the eye, meets no face
    beyond OWN_FACE_DISTANCE (its own faces at the start aside), we call it visible."""
    scene, rays = data_scenes(name)
    faces = DATA_EDGES[(name, view_name)]
    edge = next(e for e in scene.edges if tuple(sorted(e.faces)) == faces)
    s = np.linspace(0.0, 1.0, EDGE_SAMPLES // len(edge.segments) + 2)[1:-1]
    segments = Lines.of_nets([seg.control_points for seg in edge.segments], EDGE)
    points = np.concatenate([segments.points_at(k, s) for k in range(len(segments))])
    view = View.named(view_name)
    diagonal = scene.diagonal()
    clear = np.isinf(rays.nearest_hits(points, -view.direction, hlr.OWN_FACE_DISTANCE * diagonal))
    assert np.count_nonzero(clear) >= MIN_CHECKED
    hidden = hlr.hidden_at(scene, view, points[clear], np.full(np.count_nonzero(clear), -1), diagonal,
                           np.tile(faces, (np.count_nonzero(clear), 1)))
    assert not hidden.any(), f"{np.count_nonzero(hidden)} of {np.count_nonzero(clear)} points hidden"
