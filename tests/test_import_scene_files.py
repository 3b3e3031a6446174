"""Scene files (importers/scene_files.py): model files combined into one scene with
colours, materials, lights, a ground and a view; every key checked, so that a misspelt
one is an error; plain metaball files still read as before."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import importers
from illustrator.errors import InputFileError
from illustrator.lights import LightKind
from illustrator.materials import Finish

SAMPLES = Path(__file__).resolve().parents[1] / "samples"

TWO_FILES = f'''
[[body]]
file = "{SAMPLES / 'teapot.bpt'}"
name = "pot"
color = [0.7, 0.2, 0.1]

[[body]]
file = "{SAMPLES / 'interpenetrating.step'}"
material = "glass"
ior = 1.33
'''


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return path


def test_bodies_from_files_are_numbered_after_each_other(tmp_path):
    scene = importers.load(write(tmp_path, TWO_FILES), intersections=True)
    teapot = importers.load(SAMPLES / "teapot.bpt")
    step = importers.load(SAMPLES / "interpenetrating.step", intersections=True)
    assert [b.name for b in scene.bodies] == ["pot", "block", "pin"]
    assert len(scene.faces) == len(teapot.faces) + len(step.faces)
    assert {f.body for f in scene.faces[:len(teapot.faces)]} == {0}
    assert [f.body for f in scene.faces[len(teapot.faces):]] == [f.body + 1 for f in step.faces]
    offset = len(teapot.faces)
    assert [e.faces for e in scene.edges[len(teapot.edges):]] == [
        tuple(f + offset for f in e.faces) for e in step.edges]
    assert [e.bodies for e in scene.intersections] == [
        tuple(b + 1 for b in e.bodies) for e in step.intersections]
    assert scene.bodies[0].color == (0.7, 0.2, 0.1) and scene.bodies[0].material is None
    for body in scene.bodies[1:]:
        assert body.material.finish is Finish.GLASS and body.material.ior == 1.33
    assert scene.bodies[1].color is not None  # the STEP file's own colour stays


def test_lights_ground_and_view(tmp_path):
    scene = importers.load(write(tmp_path, TWO_FILES + '''
[[light]]
kind = "directional"
direction = [0.0, 0.0, -1.0]
intensity = 0.5

[[light]]
kind = "point"
position = [1.0, 2.0, 3.0]
shadows = false

[ground]
color = [0.2, 0.3, 0.4]
material = "mirror"

[view]
view = "top"
up = [1.0, 0.0, 0.0]
fov = 30.0
'''))
    one, two = scene.stage.lights
    assert one.kind is LightKind.DIRECTIONAL and one.intensity == 0.5 and one.shadows
    assert two.kind is LightKind.POINT and two.vector == (1.0, 2.0, 3.0) and not two.shadows
    assert scene.stage.ground.color == (0.2, 0.3, 0.4)
    assert scene.stage.ground.material.finish is Finish.MIRROR
    assert scene.stage.view.view == "top" and scene.stage.view.fov == 30.0


def test_a_metaball_file_is_still_one():
    scene = importers.load(SAMPLES / "water_drop.toml")
    assert len(scene.metaballs.radii) == 4


BODY = f'[[body]]\nfile = "{SAMPLES / "teapot.bpt"}"\n'

# (text after a teapot body, phrase the one-line message must hold)
BAD = [
    ("colour = [1.0, 0.0, 0.0]\n", "unknown key 'colour'"),
    ("color = [1.0, 0.0]\n", "'color' must be a list of three numbers"),
    ("color = [1.0, 0.0, 2.0]\n", "in [0, 1]"),
    ('material = "velvet"\n', "unknown material 'velvet'"),
    ("ior = 1.5\n", "'ior' is for glass only"),
    ('material = "glass"\nior = -1.0\n', "index of refraction"),
    ("specular = 2.0\n", "specular must be in [0, 1]"),
    ('[[light]]\nkind = "sun"\ndirection = [0.0, 0.0, -1.0]\n', "unknown light kind 'sun'"),
    ('[[light]]\ndirection = [0.0, 0.0, -1.0]\n', "'kind' is missing"),
    ('[[light]]\nkind = "directional"\nposition = [0.0, 0.0, 1.0]\n', "unknown key 'position'"),
    ('[[light]]\nkind = "directional"\ndirection = [0.0, 0.0, 0.0]\n', "must not be zero"),
    ('[[light]]\nkind = "point"\nposition = [0.0, 0.0, 1.0]\nintensity = -1.0\n', "intensity"),
    ('[[light]]\nkind = "point"\nposition = [0.0, 0.0, 1.0]\nshadows = 1\n', "true or false"),
    ('[ground]\nmaterial = "glass"\n', "not glass"),
    ("[ground]\nenable = false\n", "unknown key 'enable'"),
    ('[view]\nview = "sideways"\n', "unknown view 'sideways'"),
    ("[view]\neye = [1.0, 2.0, 3.0]\nfov = 30.0\n", "eye and target come together"),
    ("[view]\nfov = 190.0\n", "between 0 and 180"),
    ("[views]\nview = \"top\"\n", "unknown key 'views'"),
]


@pytest.mark.parametrize("extra,phrase", BAD)
def test_bad_scene_files(tmp_path, extra, phrase):
    with pytest.raises(InputFileError) as info:
        importers.load(write(tmp_path, BODY + extra))
    message = str(info.value)
    assert phrase in message and "\n" not in message and "scene.toml" in message


@pytest.mark.parametrize("text,phrase", [
    ("[ground]\n", "no geometry"),
    ('[[body]]\nfile = "missing.bpt"\n', "does not exist"),
    ('[[body]]\nfile = "other.toml"\n', "not a model file"),
    ('[[body]]\nname = "x"\n', "'file' is missing"),
    ("body = 3\n", "list of tables"),
    ("[[body]\n", "not valid TOML"),
])
def test_bad_bodies(tmp_path, text, phrase):
    with pytest.raises(InputFileError) as info:
        importers.load(write(tmp_path, text))
    assert phrase in str(info.value)


def test_name_for_a_file_of_several_bodies_is_an_error(tmp_path):
    text = f'[[body]]\nfile = "{SAMPLES / "interpenetrating.step"}"\nname = "both"\n'
    with pytest.raises(InputFileError, match="holds 2"):
        importers.load(write(tmp_path, text))


def test_files_are_relative_to_the_scene_file(tmp_path, monkeypatch):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "pot.bpt").write_text((SAMPLES / "teapot.bpt").read_text())
    path = write(tmp_path, '[[body]]\nfile = "parts/pot.bpt"\n')
    monkeypatch.chdir(tmp_path / "parts")
    assert importers.load(path).patch_count == 32
    np.testing.assert_equal(importers.load(path).bounding_box(),
                            importers.load(SAMPLES / "teapot.bpt").bounding_box())
