"""TOML metaball scenes: valid files give the balls they say, alone or beside patches;
every mistake a user can make is one sentence naming the file, the ball and the field."""

from pathlib import Path

import numpy as np
import pytest

import importers
from illustrator.errors import InputFileError
from illustrator.scene import Patch, ParameterMap
from importers.bpt import write_bpt
from importers.metaballs import read_metaballs

SAMPLES = Path(__file__).resolve().parents[1] / "samples"

TWO_BALLS = """\
threshold = 0.5

[[ball]]
center = [0.0, 1.0, 2.0]
radius = 1.5
density = 1.0

[[ball]]
center = [1, -2, 0.25]
radius = 2
density = -0.75
"""


def write(tmp_path: Path, text: str, name: str = "scene.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def ball_text(**fields) -> str:
    """A one-ball scene whose ball has valid fields, replaced or removed (None) by `fields`."""
    ball = {"center": "[0.0, 0.0, 0.0]", "radius": "1.0", "density": "1.0"} | fields
    lines = [f"{k} = {v}" for k, v in ball.items() if v is not None]
    return "threshold = 0.5\n[[ball]]\n" + "\n".join(lines) + "\n"


def test_valid_scene(tmp_path):
    scene = read_metaballs(write(tmp_path, TWO_BALLS))
    balls = scene.metaballs
    np.testing.assert_array_equal(balls.centers, [[0.0, 1.0, 2.0], [1.0, -2.0, 0.25]])
    np.testing.assert_array_equal(balls.radii, [1.5, 2.0])
    np.testing.assert_array_equal(balls.densities, [1.0, -0.75])
    assert balls.threshold == 0.5 and balls.radii.dtype == np.float64
    assert scene.faces == [] and [b.name for b in scene.bodies] == ["scene"]
    assert balls.body == 0
    assert scene.source == str(tmp_path / "scene.toml")


def test_name_names_the_body(tmp_path):
    scene = read_metaballs(write(tmp_path, 'name = "two blobs"\n' + TWO_BALLS))
    assert [b.name for b in scene.bodies] == ["two blobs"]


def test_patches_relative_to_the_toml_file(tmp_path, monkeypatch):
    (tmp_path / "parts").mkdir()
    net = np.ones((4, 3, 4))
    net[..., :3] = np.random.default_rng(3).standard_normal((4, 3, 3))
    patch = Patch(net, ParameterMap(0, 1), ParameterMap(0, 1))
    write_bpt([patch, patch], tmp_path / "parts" / "two.bpt")
    path = write(tmp_path, 'patches = "parts/two.bpt"\n' + TWO_BALLS)
    monkeypatch.chdir(tmp_path / "parts")  # a path relative to the working directory would miss
    scene = read_metaballs(path)
    assert len(scene.faces) == 2 and all(f.body == 0 for f in scene.faces)
    # The balls are a body of their own, after the patch file's.
    assert [b.name for b in scene.bodies] == ["two", "scene"] and scene.metaballs.body == 1
    np.testing.assert_array_equal(scene.faces[1].patches[0].control_points, net)
    assert len(scene.metaballs.radii) == 2


@pytest.mark.parametrize("name,patches", [("teapot_cup.toml", 32), ("water_drop.toml", 1)])
def test_samples_load(name, patches):
    scene = importers.load(SAMPLES / name)
    assert scene.patch_count == patches
    assert len(scene.metaballs.radii) == 4


def test_teapot_cup_has_a_hollow():
    assert np.sum(importers.load(SAMPLES / "teapot_cup.toml").metaballs.densities < 0) == 1


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.toml"):
        read_metaballs(tmp_path / "nothing.toml")


# (ball fields replaced, phrase the message must hold after "scene.toml: ball 1: ")
BAD_BALL = [
    ({"radius": "-1.0"}, "'radius' must be > 0"),
    ({"radius": "0"}, "'radius' must be > 0"),
    ({"radius": "nan"}, "'radius' must be finite"),
    ({"radius": '"1.0"'}, "'radius' must be a number"),
    ({"density": "0.0"}, "'density' must be nonzero"),
    ({"density": "true"}, "'density' must be a number"),
    ({"density": "-inf"}, "'density' must be finite"),
    ({"center": "[0.0, inf, 0.0]"}, "'center' coordinate 2 must be finite"),
    ({"center": "[0.0, 1.0]"}, "'center' must be a list of three numbers"),
    ({"center": None}, "the key 'center' is missing"),
    ({"radius": None}, "the key 'radius' is missing"),
    ({"density": None}, "the key 'density' is missing"),
    ({"raduis": "1.0"}, "unknown key 'raduis'"),
]


@pytest.mark.parametrize("fields,phrase", BAD_BALL)
def test_bad_ball(tmp_path, fields, phrase):
    with pytest.raises(InputFileError, match=rf"scene\.toml: ball 1: {phrase}"):
        read_metaballs(write(tmp_path, ball_text(**fields)))


def test_bad_ball_is_named_by_its_index(tmp_path):
    with pytest.raises(InputFileError, match=r"ball 2: 'radius' must be > 0"):
        read_metaballs(write(tmp_path, TWO_BALLS.replace("radius = 2", "radius = -2")))


# (whole file, phrase the message must hold)
BAD_SCENE = [
    ("threshold = 0.5\n", "no balls"),
    ("threshold = 0.5\nball = []\n", "no balls"),
    ("threshold = 0.5\nball = 3\n", "no balls"),
    ("threshold = 0.5\nball = [1]\n", "ball 1 must be a table"),
    (TWO_BALLS.replace("threshold = 0.5", ""), "the key 'threshold' is missing"),
    (TWO_BALLS.replace("threshold = 0.5", "threshold = -0.5"), "'threshold' must be > 0"),
    (TWO_BALLS.replace("threshold = 0.5", "threshold = nan"), "'threshold' must be finite"),
    (TWO_BALLS.replace("threshold = 0.5", "treshold = 0.5"), "unknown key 'treshold'"),
    ("name = 7\n" + TWO_BALLS, "'name' must be a non-empty string"),
    ("patches = 7\n" + TWO_BALLS, "'patches' must be a file name"),
    ('patches = "gone.bpt"\n' + TWO_BALLS, "'gone.bpt' does not exist"),
    ("threshold = 0.5\n[[ball]\n", "not valid TOML"),
]


@pytest.mark.parametrize("text,phrase", BAD_SCENE)
def test_bad_scene(tmp_path, text, phrase):
    with pytest.raises(InputFileError, match=rf"scene\.toml: .*{phrase}"):
        read_metaballs(write(tmp_path, text))


def test_error_in_the_patches_file_names_that_file(tmp_path):
    write(tmp_path, "1\n3 3\n", "broken.bpt")
    with pytest.raises(InputFileError, match=r"broken\.bpt: the file is truncated"):
        read_metaballs(write(tmp_path, 'patches = "broken.bpt"\n' + TWO_BALLS))
