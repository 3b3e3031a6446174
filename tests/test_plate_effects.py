"""Shadows, mirrors and glass in plates of small analytic scenes (issue 6, Tests): a
point on a plane under a sphere is dark, a mirror ground shows the sphere above it, and
a glass ball turns what is behind it left for right."""

from __future__ import annotations

import numpy as np

from illustrator.lights import Light
from illustrator.materials import Finish, Material
from illustrator.stage import Ground
from plate_scenes import rectangle, scene, sphere
from renderers.plate import PlateOptions, render

GREY = (0.7, 0.7, 0.7)
RED = (0.9, 0.1, 0.1)
BLUE = (0.1, 0.2, 0.9)
SUN = (Light.directional((0.0, 0.0, -1.0)),)


def pixel_of(plate, point) -> tuple[int, int]:
    """Row and column of the pixel a model point is drawn at (orthographic)."""
    xy = plate.camera.view.project_points(np.asarray(point, dtype=np.float64)[None])
    px, py = plate.camera.to_pixels(xy)[0]
    return int(py), int(px)


def sphere_over_plane():
    faces = sphere(center=(0.0, 0.0, 2.0), body=0) + [rectangle((-3, -3, 0), (6, 0, 0), (0, 6, 0), 1)]
    return scene(faces, [(RED, None), (GREY, None)])


def test_shadow_under_a_sphere():
    options = PlateOptions(width=120, height=90, samples=1, lights=SUN, ground=False)
    shadowed = render(sphere_over_plane(), "iso", options=options)
    under, beside = pixel_of(shadowed, (0, 0, 0)), pixel_of(shadowed, (2.2, -2.2, 0))
    dark, bright = shadowed.image[under].astype(float), shadowed.image[beside].astype(float)
    assert dark.max() < 0.6 * bright.min(), (dark, bright)
    unshadowed = render(sphere_over_plane(), "iso", options=PlateOptions(
        width=120, height=90, samples=1, lights=SUN, ground=False, shadows=False))
    np.testing.assert_allclose(unshadowed.image[under], shadowed.image[beside], atol=2)


def test_the_ground_casts_a_contact_shadow():
    """The default ground, under a sphere lit from straight above: dark within the
    sphere's footprint (on the side toward the eye, where the sphere does not hide it),
    lit beside it; without shadow rays lit in both places."""
    red = scene(sphere(center=(0.0, 0.0, 2.0)), [(RED, None)])
    floor = red.bounding_box()[0][2]
    under, beside = (-0.6, -0.6, floor), (-1.2, -0.3, floor)  # 0.85 and 1.24 off the axis
    options = PlateOptions(width=120, height=90, samples=1, lights=SUN)
    plate = render(red, "1,1,-1", options=options)
    dark, bright = (plate.image[pixel_of(plate, p)].astype(float) for p in (under, beside))
    assert dark.max() < 0.6 * bright.min(), (dark, bright)
    lit = render(red, "1,1,-1", options=PlateOptions(width=120, height=90, samples=1,
                                                     lights=SUN, shadows=False))
    np.testing.assert_allclose(lit.image[pixel_of(lit, under)], bright, atol=3)


def test_mirror_ground_reflects_the_sphere():
    red = scene(sphere(center=(0.0, 0.0, 2.0)), [(RED, None)])
    base = dict(width=120, height=90, samples=1, lights=SUN)
    diffuse = render(red, "iso", options=PlateOptions(**base, ground=Ground(color=GREY)))
    mirror = render(red, "iso", options=PlateOptions(
        **base, ground=Ground(color=GREY, material=Material(Finish.MIRROR))))
    plane = red.bounding_box()[0][2]
    image_of_centre = (0.0, 0.0, 2.0 * plane - 2.0)  # the centre mirrored in the ground
    at = pixel_of(mirror, image_of_centre)
    r, g, b = mirror.image[at].astype(float)
    assert r > 1.5 * g and r > 1.5 * b, mirror.image[at]
    r, g, b = diffuse.image[at].astype(float)
    assert abs(r - g) < 12 and abs(g - b) < 20, diffuse.image[at]  # the grey ground itself


def test_glass_ball_inverts_what_is_behind_it():
    """A ball lens of index 1.5 focuses parallel light 1.5 radii from its centre; the
    backdrop 3 radii behind it is past the focus, so through the ball the red left half
    of the backdrop shows on the right and the blue right half on the left."""
    faces = sphere(body=0) + [rectangle((-4, 3, -3), (0, 0, 6), (4, 0, 0), 1),
                              rectangle((0, 3, -3), (0, 0, 6), (4, 0, 0), 2)]
    glass = scene(faces, [((1.0, 1.0, 1.0), Material(Finish.GLASS, ior=1.5)), (RED, None),
                          (BLUE, None)])
    lights = (Light.directional((0.3, 1.0, -0.2)),)
    plate = render(glass, "front", options=PlateOptions(width=120, height=90, samples=1,
                                                        lights=lights, ground=False))
    right = plate.camera.view.right  # +x in the front view
    assert np.allclose(right, [1, 0, 0])

    def hue(x):
        # Below the middle, clear of the highlight.
        r, _, b = plate.image[pixel_of(plate, (x, 0.0, -0.4))].astype(float)
        return "red" if r > 1.5 * b else "blue" if b > 1.5 * r else "neither"

    assert [hue(-1.5), hue(-0.4), hue(0.4), hue(1.5)] == ["red", "blue", "red", "blue"]
