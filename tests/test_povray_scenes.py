"""The POV-Ray scenes `bench plate` writes from ours: what POV-Ray is told, checked
without POV-Ray (test_bench_plate.py renders them)."""

import re
from pathlib import Path

import numpy as np
import pytest

import importers
from illustrator.bench import povray_scenes as pov
from illustrator.lights import Light
from illustrator.scene import Face, Metaballs, Patch, ParameterMap, Scene
from renderers.plate import PlateOptions, make_camera
from renderers.sampling import pixel_samples
from renderers.surfaces import surfaces

SAMPLES = Path(__file__).resolve().parents[1] / "samples"


def _look(scene, lights=(Light.directional((0.0, 0.0, -1.0)),)):
    box = scene.bounding_box()
    return pov.Look(surfaces(scene, None), lights, 0.1, True, np.array([0.5, 0.5, 0.5]),
                    0.5 * (box[0] + box[1]))


def _vector(text):
    return np.array([float(x) for x in text.split(",")])


def test_wyvill_slope_bound_is_the_fields_steepest_slope():
    r = np.linspace(0.0, 1.0, 200001)  # in units of R
    x = r * r
    slope = np.abs(np.gradient((1 - x) ** 2 * (1 - 4 * x / 9), r))
    assert pov.wyvill_slope_bound() == pytest.approx(slope.max(), rel=1e-6)


@pytest.mark.parametrize("fov", [None, 40.0])
def test_povray_camera_casts_our_rays_through_pixel_centres(fov):
    scene = importers.load(SAMPLES / "teapot.bpt")
    camera = make_camera(scene, "iso", None, PlateOptions(40, 30, perspective=fov),
                         scene.bounding_box())
    text = pov.scene_text(scene, camera, _look(scene), pov.BallShape.BLOB)
    block = re.search(r"camera \{(.*?)\}", text, re.DOTALL).group(1)
    field = {k: _vector(v) for k, v in re.findall(r"(location|direction|right|up) <([^>]*)>", block)}
    # POV-Ray 3.7: pixel (i, j) at x0 = (i + 0.5) / W - 0.5, y0 = 0.5 - (j + 0.5) / H.
    i, j = np.array([0, 39, 17]), np.array([0, 29, 11])
    x0, y0 = (i + 0.5) / 40 - 0.5, 0.5 - (j + 0.5) / 30
    origins, directions = camera.rays(*pixel_samples(j * 40 + i, 40, 1))
    if fov is None:
        assert "orthographic" in block
        expected = field["location"] + x0[:, None] * field["right"] + y0[:, None] * field["up"]
        np.testing.assert_allclose(origins, expected, atol=1e-12 * scene.diagonal())
        np.testing.assert_allclose(directions, np.broadcast_to(field["direction"], directions.shape))
    else:
        assert "perspective" in block
        d = field["direction"] + x0[:, None] * field["right"] + y0[:, None] * field["up"]
        np.testing.assert_allclose(directions, d / np.linalg.norm(d, axis=1, keepdims=True), atol=1e-14)
        np.testing.assert_allclose(origins, np.broadcast_to(field["location"], origins.shape))


def test_metaballs_as_blob_and_as_isosurface_of_the_wyvill_field():
    balls = Metaballs(centers=[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], radii=[1.0, 2.0],
                      densities=[1.0, -0.5], threshold=0.3)
    scene = Scene(metaballs=balls)
    camera = make_camera(scene, "front", None, PlateOptions(8, 8), scene.bounding_box())
    blob = pov.scene_text(scene, camera, _look(scene), pov.BallShape.BLOB)
    assert blob.count("strength") == 2 and "threshold 0.29999999999999999" in blob
    iso = pov.scene_text(scene, camera, _look(scene), pov.BallShape.ISOSURFACE)
    # POV-Ray's function, evaluated as Python (its syntax here is Python's but for
    # select), against Wyvill's field as DESIGN.md states it in r / R.
    body = re.search(r"function\(s\) \{ (.*?) \}", iso).group(1)
    wyvill = eval(f"lambda s: {body}", {"select": lambda a, b, c: np.where(a < 0, b, c)})
    function = re.search(r"function \{ (.*?) \}\n", iso).group(1)
    p = np.random.default_rng(3).uniform(-2.5, 3.5, size=(1000, 3))
    ours = eval(function, {"Wyvill": wyvill, "x": p[:, 0], "y": p[:, 1], "z": p[:, 2]})
    field = 0.0
    for c, radius, q in zip(balls.centers, balls.radii, balls.densities):
        r = np.minimum(np.linalg.norm(p - c, axis=1) / radius, 1.0)
        field = field + q * (-(4 / 9) * r ** 6 + (17 / 9) * r ** 4 - (22 / 9) * r ** 2 + 1)
    np.testing.assert_allclose(ours, balls.threshold - field, atol=1e-14)
    gradient = float(re.search(r"max_gradient (\S+)", iso).group(1))
    assert gradient >= pov.wyvill_slope_bound() * (1.0 / 1.0 + 0.5 / 2.0)


def test_rational_patches_are_refused():
    points = np.ones((4, 4, 4))
    points[..., :3] = np.random.default_rng(1).random((4, 4, 3))
    points[1, 1, 3] = 2.0  # one weight off: a rational patch
    unit = ParameterMap(0.0, 1.0)
    face = Face([Patch(points, unit, unit)], [], "bezier", 0)
    scene = Scene(faces=[face])
    camera = make_camera(scene, "front", None, PlateOptions(8, 8), scene.bounding_box())
    with pytest.raises(pov.UnsupportedScene, match="rational"):
        pov.scene_text(scene, camera, _look(scene), pov.BallShape.BLOB)
