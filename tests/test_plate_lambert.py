"""A plate of a sphere of exact rational patches lit by one directional light, with no
ambient light and no highlight, has Lambert's profile: every pixel whose centre is more
than half a pixel inside or outside the outline is within 1/255 of
    srgb(albedo * intensity * max(0, n . l))
computed from the analytic sphere (issue 6, Tests)."""

from __future__ import annotations

import numpy as np
import pytest

from illustrator.lights import Light
from plate_scenes import lambert_sphere
from renderers.plate import PlateOptions, render

BLACK = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


@pytest.mark.parametrize("view,travel,intensity", [
    ("front", (1.0, 0.4, -0.3), 1.0),  # from the left: half the sphere dark, the terminator in view
    ("iso", (-0.2, 0.5, -1.0), 0.7),
    ("1,0.3,-0.2", (0.0, 0.0, -1.0), 1.2),  # overexposed at the top: clipped at 255
])
def test_lambert_profile(view, travel, intensity):
    color = (0.8, 0.6, 0.4)
    options = PlateOptions(width=72, height=60, samples=1, ambient=0.0, ground=False,
                           lights=(Light.directional(travel, intensity),), background=BLACK)
    plate = render(lambert_sphere(color), view, options=options)
    cam = plate.camera
    px, py = np.meshgrid(np.arange(cam.width) + 0.5, np.arange(cam.height) + 0.5)
    origins, directions = cam.rays(px.ravel(), py.ravel())
    # The ray's nearest point to the centre, and its distance r from it.
    along = -np.einsum("ij,ij->i", origins, directions)
    closest = origins + along[:, None] * directions
    r = np.linalg.norm(closest, axis=1)
    inside = r < 1.0
    hit = closest - np.sqrt(np.maximum(1.0 - r ** 2, 0.0))[:, None] * directions
    to_light = -np.asarray(travel) / np.linalg.norm(travel)
    cosine = np.maximum(hit @ to_light, 0.0)
    expected = np.where(inside[:, None], linear_to_srgb(srgb_to_linear(color) * intensity
                                                        * cosine[:, None]), 0.0) * 255.0
    judged = np.abs(r - 1.0) > 0.5 * cam.pixel
    got = plate.image.reshape(-1, 3).astype(np.float64)
    error = np.abs(got - expected)[judged]
    assert np.count_nonzero(judged & inside) > 500
    if view == "front":
        assert np.any(judged & inside & (cosine == 0.0))  # the dark side is in view
    assert error.max() <= 1.0, f"worst pixel off by {error.max():.2f}/255"
