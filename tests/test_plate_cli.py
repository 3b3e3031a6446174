"""`illustrate plate` on the command line (issue 6, deliverable 3): a PNG of the asked
size for good input; for bad input exit 2, one line on stderr and no file left behind;
a scene with nothing in view gives a plain background and a warning."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from illustrator.cli import main

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
TEAPOT = SAMPLES / "teapot.bpt"


def run(argv, capsys):
    """Exit code, stdout, stderr; argparse's usage errors exit through SystemExit."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exit_:
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


def test_plate_of_the_teapot(tmp_path, capsys):
    out = tmp_path / "teapot.png"
    code, stdout, err = run(["plate", TEAPOT, "-o", out, "--size", "80x60", "--view", "front",
                             "--samples", "2"], capsys)
    assert code == 0, err
    assert stdout == "" and err == ""  # no progress when stderr is not a terminal
    image = Image.open(out)
    assert image.size == (80, 60) and image.mode == "RGB"
    camera = json.loads(image.text["illustrator"])["camera"]
    assert np.allclose(camera["direction"], [0, 1, 0])
    pixels = np.asarray(image).astype(int)
    assert pixels.std() > 10  # a shaded teapot, not a plain background
    assert [p.name for p in tmp_path.iterdir()] == ["teapot.png"]


def test_options_perspective_lights_ground_overlay(tmp_path, capsys):
    plain = tmp_path / "plain.png"
    assert run(["plate", TEAPOT, "-o", plain, "--size", "64x48", "--samples", "1",
                "--no-ground"], capsys)[0] == 0
    lines = tmp_path / "lines.png"
    assert run(["plate", TEAPOT, "-o", lines, "--size", "64x48", "--samples", "1",
                "--no-ground", "--overlay"], capsys)[0] == 0
    a, b = (np.asarray(Image.open(p)).astype(int) for p in (plain, lines))
    assert np.count_nonzero(np.abs(a - b).max(axis=-1) > 40) > 30  # the drawn lines
    persp = tmp_path / "persp.png"
    code, _, err = run(["plate", TEAPOT, "-o", persp, "--size", "64x48", "--perspective", "40",
                        "--lights", "point:5,-5,8:1.5;directional:0,0,-1:0.3"], capsys)
    assert code == 0, err
    assert "eye" in json.loads(Image.open(persp).text["illustrator"])["camera"]


BAD = [
    (["--size", "0x48"], "size"),
    (["--size=-5x48"], "size"),
    (["--size", "64"], "WIDTHxHEIGHT"),
    (["--samples", "0"], "samples"),
    (["--view", "sideways"], "unknown view 'sideways'"),
    (["--lights", "sun:1,2,3"], "unknown kind 'sun'"),
    (["--perspective", "180"], "field of view"),
    (["--perspective", "--overlay"], "orthographic"),
]


@pytest.mark.parametrize("extra,phrase", BAD)
def test_bad_options(extra, phrase, tmp_path, capsys):
    out = tmp_path / "x.png"
    code, stdout, err = run(["plate", TEAPOT, "-o", out, *extra], capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and phrase in err, err
    assert stdout == "" and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("target,phrase", [
    ("missing/x.png", "does not exist"),
    ("file.txt/x.png", "does not exist"),  # a file where the folder should be
    ("x.jpg", ".png"),
    ("folder", ".png"),
])
def test_unwritable_output(target, phrase, tmp_path, capsys):
    (tmp_path / "file.txt").write_text("not a folder")
    (tmp_path / "folder").mkdir()
    before = sorted(p.name for p in tmp_path.iterdir())
    code, _, err = run(["plate", TEAPOT, "-o", tmp_path / target, "--size", "8x6"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and phrase in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_write_failure_leaves_no_partial_file(tmp_path, monkeypatch, capsys):
    """The encoder failing half-way (a full disk) leaves neither the PNG nor a temporary."""
    from PIL import Image as PilImage

    def broken_save(self, fp, *args, **kwargs):
        fp.write(b"\x89PNG half")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(PilImage.Image, "save", broken_save)
    code, _, err = run(["plate", TEAPOT, "-o", tmp_path / "x.png", "--size", "8x6"], capsys)
    assert code == 2 and "No space left" in err
    assert list(tmp_path.iterdir()) == []


def test_bad_input_file(tmp_path, capsys):
    bad = tmp_path / "bad.bpt"
    bad.write_text("2\n3 3\n1 2\n")
    code, _, err = run(["plate", bad, "-o", tmp_path / "x.png"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["bad.bpt"]


def test_nothing_in_view_gives_the_background_and_a_warning(tmp_path, capsys):
    scene = tmp_path / "away.toml"
    scene.write_text(f'[[body]]\nfile = "{TEAPOT}"\n\n[view]\neye = [0.0, -10.0, 1.0]\n'
                     'target = [0.0, -20.0, 1.0]\nfov = 30.0\n')
    out = tmp_path / "away.png"
    code, _, err = run(["plate", scene, "-o", out, "--size", "40x30", "--no-ground"], capsys)
    assert code == 0
    assert err.strip().splitlines() == ["illustrate: warning: nothing in view: the plate shows "
                                        "only the background"]
    pixels = np.asarray(Image.open(out)).astype(int)
    # The backdrop's gradient: every row one colour, lighter at the top.
    assert np.all(pixels == pixels[:, :1]) and pixels[0].sum() > pixels[-1].sum()


def test_help_and_the_console_script():
    # The installed script, in a process of its own (`python -m` from the checkout would
    # import the source tree, which has no compiled kernel in a non-editable install).
    illustrate = str(Path(sys.executable).with_name("illustrate"))
    result = subprocess.run([illustrate, "plate", "--help"], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    for option in ("--view", "--up", "--size", "--samples", "--lights", "--ground",
                   "--overlay", "--perspective"):
        assert option in result.stdout
