"""Metaballs and patches answered by one scene.intersect: a ball in front of a patch is
the hit, and the reverse; intersect_all lists both in order; shadow rays (any_hit) are
blocked by either; bodies are reported per hit; the seed's mixed scene
(samples/teapot_cup.toml) both ways. Bad balls raise InvalidInputError naming the ball."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import importers
from illustrator.errors import InvalidInputError
from illustrator.rays import METABALLS
from illustrator.scene import Body, Face, Metaballs, ParameterMap, Patch, Scene

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
UP, DOWN = [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]


def plane_and_ball() -> Scene:
    """The square z = 0, |x|, |y| <= 2 (body 0) and one ball at (0, 0, 1), R = 1, q = 1,
    T = 1/2 (body 1): its surface is the sphere of radius 1/2, so z in [0.5, 1.5]."""
    net = np.ones((2, 2, 4))
    net[..., :3] = [[[-2, -2, 0], [-2, 2, 0]], [[2, -2, 0], [2, 2, 0]]]
    face = Face([Patch(net, ParameterMap(0, 1), ParameterMap(0, 1))], [], "plane", body=0)
    balls = Metaballs([[0.0, 0.0, 1.0]], [1.0], [1.0], 0.5, body=1)
    return Scene(faces=[face], bodies=[Body("plane"), Body("drop")], metaballs=balls)


def test_ball_in_front_of_a_patch():
    h = plane_and_ball().intersect([0.0, 0.0, 5.0], DOWN)
    assert h.hit[0] and h.face[0] == METABALLS and h.patch[0] == -1 and h.body[0] == 1
    assert h.t[0] == pytest.approx(3.5, abs=1e-12)
    assert np.isnan(h.u[0]) and np.isnan(h.v[0])
    np.testing.assert_allclose(h.normal[0], UP, atol=1e-12)


def test_patch_in_front_of_a_ball():
    h = plane_and_ball().intersect([0.0, 0.0, -5.0], UP)
    assert h.face[0] == 0 and h.patch[0] == 0 and h.body[0] == 0
    assert h.t[0] == pytest.approx(5.0, abs=1e-12)


def test_misses_and_the_hit_flag():
    h = plane_and_ball().intersect([[5.0, 0.0, 1.0], [0.0, 0.0, 5.0]], [[0.0, 1.0, 0.0], DOWN])
    np.testing.assert_array_equal(h.hit, [False, True])
    assert np.isinf(h.t[0]) and h.face[0] == -1 and h.patch[0] == -1 and h.body[0] == -1
    assert h.body.dtype == np.int32


def test_t_max_stops_before_the_ball():
    h = plane_and_ball().intersect([0.0, 0.0, 5.0], DOWN, t_max=3.4)
    assert not h.hit[0]


def test_exit_of_a_liquid():
    """The refraction of a plate needs where a ray leaves: nearest hit just past the
    entry is the exit, with the outward normal."""
    scene = plane_and_ball()
    h = scene.intersect([0.0, 0.0, 5.0], DOWN, t_min=3.5 + 1e-9)
    assert h.face[0] == METABALLS and h.t[0] == pytest.approx(4.5, abs=1e-12)
    np.testing.assert_allclose(h.normal[0], DOWN, atol=1e-12)


def test_intersect_all_lists_balls_and_patches_in_order():
    a = plane_and_ball().intersect_all([[0.0, 0.0, 5.0], [1.9, 1.9, 5.0]], [DOWN, DOWN])
    np.testing.assert_array_equal(a.counts(), [3, 1])
    first = a.of_ray(0)
    np.testing.assert_allclose(a.t[first], [3.5, 4.5, 5.0], atol=1e-12)
    np.testing.assert_array_equal(a.face[first], [METABALLS, METABALLS, 0])
    np.testing.assert_array_equal(a.body[first], [1, 1, 0])
    np.testing.assert_array_equal(a.patch[first], [-1, -1, 0])
    np.testing.assert_allclose(a.normal[first], [UP, DOWN, UP], atol=1e-12)


def test_shadow_rays():
    """any_hit from points on the plane toward a light overhead: under the ball the ray
    is blocked by the ball, in the open it is not; from below, by the plane."""
    scene = plane_and_ball()
    o = [[0.0, 0.0, 1e-9], [1.9, 1.9, 1e-9], [0.0, 0.0, -1.0]]
    h = scene.intersect(o, [UP, UP, UP], t_min=0.0, t_max=10.0, any_hit=True)
    np.testing.assert_array_equal(h.hit, [True, False, True])
    assert h.face[0] == METABALLS and h.face[2] == 0


def test_only_metaballs():
    scene = Scene(metaballs=Metaballs([[0.0, 0.0, 0.0]], [2.0], [1.0], 0.5))
    h = scene.intersect([0.0, -5.0, 0.0], [0.0, 1.0, 0.0])
    assert h.face[0] == METABALLS and h.t[0] == pytest.approx(4.0, abs=1e-12)


def test_nothing_to_intersect():
    with pytest.raises(InvalidInputError, match="no patches or metaballs"):
        Scene().intersect([0.0, 0.0, 0.0], UP)


@pytest.fixture(scope="module")
def teapot_cup():
    return importers.load(SAMPLES / "teapot_cup.toml")


def test_mixed_scene_bodies(teapot_cup):
    assert [b.name for b in teapot_cup.bodies] == ["teapot", "teapot and cup"]
    assert teapot_cup.metaballs.body == 1 and all(f.body == 0 for f in teapot_cup.faces)


def test_mixed_scene_both_ways(teapot_cup):
    """Along y at the height of the cup's rim: from -y the teapot comes first, from +y
    the cup (then, behind it, the teapot)."""
    o = [[0.0, -10.0, 1.0], [0.0, 10.0, 1.0]]
    d = [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]
    h = teapot_cup.intersect(o, d)
    assert h.face[0] >= 0 and h.body[0] == 0
    assert h.face[1] == METABALLS and h.body[1] == 1
    a = teapot_cup.intersect_all(o, d)
    behind = a.of_ray(1)
    assert a.t[behind][0] == h.t[1] and np.all(np.diff(a.t[behind]) >= 0)
    # Through the cup: in through its wall, across the hollow, out through the far wall.
    assert list(a.face[behind][:4]) == [METABALLS] * 4 and a.face[behind][4] >= 0


def test_shadow_of_the_cup(teapot_cup):
    """A point on the ground under the cup is shadowed from a light above; a point
    between teapot and cup is not."""
    o = [[0.0, 3.5, 0.0], [0.0, 2.3, 0.0]]
    h = teapot_cup.intersect(o, [UP, UP], t_min=1e-9, t_max=100.0, any_hit=True)
    np.testing.assert_array_equal(h.hit, [True, False])


@pytest.mark.parametrize("field,value,message", [
    ("radii", [0.0], "ball 0: the radius must be positive"),
    ("radii", [-1.0], "ball 0: the radius must be positive"),
    ("radii", [np.nan], "ball 0: the radius must be positive"),
    ("centers", [[0.0, np.nan, 0.0]], "ball 0: the centre is not finite"),
    ("densities", [np.inf], "ball 0: the density is not finite"),
    ("threshold", 0.0, "the threshold must be positive"),
    ("threshold", -0.5, "the threshold must be positive"),
    ("threshold", np.nan, "the threshold must be positive"),
    ("radii", [1.0, 1.0], "centers need shape"),
])
def test_bad_balls(field, value, message):
    balls = Metaballs([[0.0, 0.0, 0.0]], [1.0], [1.0], 0.5)
    setattr(balls, field, np.asarray(value, dtype=np.float64))
    with pytest.raises(InvalidInputError, match=message):
        Scene(metaballs=balls).intersect([0.0, 0.0, -5.0], UP)


def test_too_many_overlapping_balls():
    """More balls through one point than the kernel walks at once: an error, not a
    wrong answer."""
    balls = Metaballs(np.zeros((200, 3)), np.ones(200), np.ones(200), 0.5)
    with pytest.raises(InvalidInputError, match="200 balls overlap"):
        Scene(metaballs=balls).intersect([0.0, 0.0, -5.0], UP)
