"""Plate cameras and samples: the orthographic camera is the drawing's view (the same
origin and axes as `illustrate draw`), fitted to the box with its margin; the perspective
camera fits every corner of the box; N samples per pixel stratify both directions and
are the same whatever else is rendered with them."""

from __future__ import annotations

import numpy as np
import pytest

from illustrator.view import View
from renderers import camera as cameras
from renderers.sampling import pixel_samples

BOX = np.array([[-1.0, -2.0, 0.0], [3.0, 1.0, 1.5]])
CORNERS = np.array([[BOX[i][0], BOX[j][1], BOX[k][2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])


@pytest.mark.parametrize("name", ["front", "top", "iso", "1,2,-0.5"])
@pytest.mark.parametrize("size", [(100, 80), (60, 120)])
def test_orthographic_fits_the_box_with_its_margin(name, size):
    cam = cameras.orthographic(View.named(name), BOX, *size)
    assert np.allclose(cam.view.origin, BOX.mean(axis=0))  # as draw() sets it
    pixels = cam.to_pixels(cam.view.project_points(CORNERS))
    margin = cameras.FIT_MARGIN * min(size)
    low, high = pixels.min(axis=0), pixels.max(axis=0)
    assert np.all(low >= margin - 1e-9) and np.all(high <= np.array(size) - margin + 1e-9)
    # Fitted: the box spans the usable width or height exactly, and is centred.
    spans = (high - low) / (np.array(size) - 2 * margin)
    assert spans.max() == pytest.approx(1.0)
    assert np.allclose(low + high, size)


def test_orthographic_rays_run_along_the_view_through_their_pixels():
    cam = cameras.orthographic(View.named("iso"), BOX, 100, 80)
    px, py = np.array([0.5, 50.0, 99.5]), np.array([0.5, 40.0, 79.5])
    origins, directions = cam.rays(px, py)
    assert np.allclose(directions, cam.view.direction)
    np.testing.assert_allclose(cam.to_pixels(cam.view.project_points(origins)),
                               np.stack([px, py], axis=1), atol=1e-9)
    assert np.all(cam.view.depth(origins) < cam.view.depth(CORNERS).min())  # they start outside


@pytest.mark.parametrize("fov", [20.0, 60.0, 120.0])
def test_perspective_fits_every_corner(fov):
    cam = cameras.perspective(View.named("iso"), BOX, 120, 90, fov)
    rel = CORNERS - cam.eye
    z = rel @ cam.view.direction
    assert np.all(z > 0)
    x, y = rel @ cam.view.right / z, rel @ cam.view.up / z
    usable = 1.0 - 2.0 * cameras.FIT_MARGIN * 90 / 120
    half = np.array([60, 45]) * cam.pixel * usable
    fill = max(np.abs(x).max() / half[0], np.abs(y).max() / half[1])
    assert fill == pytest.approx(1.0, abs=1e-6)
    # The centre pixel's ray passes through the box's centre.
    o, d = cam.rays(np.array([60.0]), np.array([45.0]))
    centre = BOX.mean(axis=0)
    assert np.linalg.norm(np.cross(centre - o[0], d[0])) < 1e-9


def test_a_camera_standing_at_an_eye():
    cam = cameras.looking((10.0, 0.0, 0.0), (0.0, 0.0, 0.0), None, 40, 30, 45.0)
    o, d = cam.rays(np.array([20.0]), np.array([15.0]))
    assert np.allclose(o, [10, 0, 0]) and np.allclose(d, [-1, 0, 0])


@pytest.mark.parametrize("samples", [2, 4, 5, 9])
def test_samples_stratify_rows_and_columns_of_each_pixel(samples):
    width = 7
    pixels = np.arange(3 * width)
    px, py = pixel_samples(pixels, width, samples)
    px, py = px.reshape(-1, samples), py.reshape(-1, samples)
    column, row = pixels % width, pixels // width
    sx, sy = (px - column[:, None]) * samples, (py - row[:, None]) * samples
    assert np.all((sx >= 0) & (sx < samples) & (sy >= 0) & (sy < samples))
    for cells in (np.floor(sx), np.floor(sy)):
        assert np.all(np.sort(cells, axis=1) == np.arange(samples))


def test_samples_do_not_depend_on_their_company():
    alone = pixel_samples(np.array([123]), 50, 4)
    among = pixel_samples(np.array([7, 123, 2000]), 50, 4)
    np.testing.assert_array_equal(alone[0], among[0][4:8])
    np.testing.assert_array_equal(alone[1], among[1][4:8])
    other_seed = pixel_samples(np.array([123]), 50, 4, seed=1)
    assert not np.array_equal(alone[0], other_seed[0])


def test_one_sample_is_the_pixel_centre():
    px, py = pixel_samples(np.array([0, 11]), 10, 1)
    assert px.tolist() == [0.5, 1.5] and py.tolist() == [0.5, 1.5]
