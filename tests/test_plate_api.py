"""`illustrator.plate`: the Python API of plates (a typed Plate with its image, camera and
per-stage rays and seconds), deterministic output, adaptive anti-aliasing close to
sampling every pixel, and the line overlay on the drawing's own lines."""

from __future__ import annotations

import json
from pathlib import Path

import cadquery as cq
import numpy as np
import pytest
from PIL import Image

import illustrator
import importers
from illustrator import Plate, PlateOptions
from renderers.plate import PlateError

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
SMALL = dict(width=64, height=48)


def test_plate_of_a_path(tmp_path):
    plate = illustrator.plate(SAMPLES / "teapot.bpt", view="front", options=PlateOptions(**SMALL))
    assert isinstance(plate, Plate)
    assert plate.image.shape == (48, 64, 3) and plate.image.dtype == np.uint8
    stages = plate.stats.as_dict()["stages"]
    assert stages["primary"]["rays"] >= 1 and stages["shadow"]["rays"] >= 1
    assert all(s["seconds"] >= 0 for s in stages.values())
    assert plate.stats.rays == sum(s["rays"] for s in stages.values())
    plate.save(tmp_path / "t.png")
    saved = Image.open(tmp_path / "t.png")
    np.testing.assert_array_equal(np.asarray(saved), plate.image)
    assert json.loads(saved.text["illustrator"])["camera"]["width"] == 64
    with pytest.raises(PlateError, match=".png"):
        plate.save(tmp_path / "t.jpg")


def test_plate_of_a_shape_and_the_same_image_every_time():
    box = cq.Workplane().box(2, 3, 1)
    one = illustrator.plate(box, options=PlateOptions(**SMALL))
    two = illustrator.plate(box, options=PlateOptions(**SMALL))
    np.testing.assert_array_equal(one.image, two.image)


@pytest.mark.parametrize("bad", [dict(width=0), dict(height=-2), dict(samples=0),
                                 dict(width=2.5), dict(perspective=0.0), dict(ambient=-1.0),
                                 dict(max_depth=-1), dict(world_up=(0.0, 0.0, 0.0))])
def test_bad_options(bad):
    with pytest.raises(PlateError):
        PlateOptions(**{**SMALL, **bad})


def test_adaptive_samples_are_close_to_sampling_every_pixel():
    scene = importers.load(SAMPLES / "interpenetrating.step")
    adaptive = illustrator.plate(scene, options=PlateOptions(width=96, height=72, samples=6))
    uniform = illustrator.plate(scene, options=PlateOptions(width=96, height=72, samples=6,
                                                            adaptive=False))
    refined = adaptive.stats.refined_pixels
    assert 0 < refined < 0.4 * 96 * 72 and uniform.stats.refined_pixels == 96 * 72
    diff = np.abs(adaptive.image.astype(int) - uniform.image.astype(int))
    assert diff.mean() < 1.0 and np.mean(diff > 8) < 0.01


def test_overlay_lines_lie_on_the_model_edges():
    """Every pixel the overlay darkens is within two pixels of an edge of the box."""
    scene = importers.load(cq.Workplane().box(2, 3, 1), intersections=True)
    options = dict(width=120, height=90, samples=1, ground=False)
    plain = illustrator.plate(scene, options=PlateOptions(**options))
    lines = illustrator.plate(scene, options=PlateOptions(**options, overlay=True))
    changed = np.argwhere(np.abs(lines.image.astype(int) - plain.image.astype(int)).max(axis=-1) > 30)
    assert len(changed) > 100
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1.5, 1.5) for z in (-0.5, 0.5)])
    ends = [(a, b) for a in range(8) for b in range(a + 1, 8)
            if np.count_nonzero(corners[a] != corners[b]) == 1]
    cam = lines.camera
    pix = cam.to_pixels(cam.view.project_points(corners))
    centres = changed[:, ::-1] + 0.5  # (x, y) of the changed pixels

    def distance_to(a, b):
        ab = pix[b] - pix[a]
        s = np.clip(((centres - pix[a]) @ ab) / (ab @ ab), 0.0, 1.0)
        return np.linalg.norm(centres - (pix[a] + s[:, None] * ab), axis=1)

    nearest = np.min([distance_to(a, b) for a, b in ends], axis=0)
    assert nearest.max() <= 2.0
