"""`illustrate draw` on the command line (issue 5 deliverable 3; DESIGN.md "Output
conventions": exit 0 on success, 2 on bad input with one line on stderr, never a
partial output file)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from illustrator.cli import main
from illustrator.view import NAMED_VIEWS
from svg_reading import read_svg

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
BRACKET = SAMPLES / "bracket.step"


def run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("view", [*NAMED_VIEWS, "1,-2,0.5"])
def test_draw_bracket_in_every_view(view, tmp_path, capsys):
    out = tmp_path / "bracket.svg"
    code, stdout, err = run(["draw", BRACKET, "-o", out, "--view", view, "--hidden"], capsys)
    assert code == 0, err
    assert err == ""  # no progress when stderr is not a terminal
    svg = read_svg(out)
    assert len(svg.select("visible")) >= 3
    d = np.array(NAMED_VIEWS[view][0]) if view in NAMED_VIEWS else np.array([1.0, -2.0, 0.5])
    assert np.allclose(svg.view["direction"], d / np.linalg.norm(d))
    # The whole bracket (70 x 50 x 60 mm) is in the drawing.
    pts = svg.samples()
    extent = pts.max(axis=0) - pts.min(axis=0)
    assert 40 < max(extent) < 110
    assert [p.name for p in tmp_path.iterdir()] == ["bracket.svg"]


def test_draw_options_smooth_up_tolerance(tmp_path, capsys):
    out = tmp_path / "b.svg"
    code, _, err = run(["draw", BRACKET, "-o", out, "--view", "front", "--up", "1,0,0",
                        "--smooth", "--tolerance", "0.01"], capsys)
    assert code == 0, err
    svg = read_svg(out)
    assert np.allclose(svg.view["up"], [1, 0, 0])
    assert svg.tolerance == pytest.approx(0.01)
    assert svg.select("smooth")


def test_up_along_the_view_direction_picks_another_up(tmp_path, capsys):
    """Decision: an up vector parallel to the view direction is replaced silently by
    the next axis (View.orthographic); the drawing is still made."""
    out = tmp_path / "b.svg"
    code, _, err = run(["draw", BRACKET, "-o", out, "--view", "top", "--up", "0,0,5"], capsys)
    assert code == 0, err
    svg = read_svg(out)
    up, d = np.asarray(svg.view["up"]), np.asarray(svg.view["direction"])
    assert abs(up @ d) < 1e-12 and np.isclose(up @ up, 1)
    assert svg.select("visible")


def _one_error_line(err):
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("args,fragment", [
    (["missing.step"], "missing.step"),
    ([BRACKET, "--view", "sideways"], "unknown view"),
    ([BRACKET, "--view", "1,2"], "unknown view"),
    ([BRACKET, "--view", "0,0,0"], "direction"),
    ([BRACKET, "--up", "0,0,0"], "up"),
    ([BRACKET, "--tolerance", "0"], "tolerance"),
    ([BRACKET, "--tolerance", "-1"], "tolerance"),
    ([BRACKET, "--tolerance", "nan"], "tolerance"),
    ([SAMPLES / "README.md"], "unknown file type"),
], ids=["missing", "unknown-view", "short-view", "zero-view", "zero-up", "tol-0", "tol-neg",
        "tol-nan", "not-a-model"])
def test_bad_input_exit_2_one_line(args, fragment, tmp_path, capsys):
    out = tmp_path / "x.svg"
    code, _, err = run(["draw", *args, "-o", out], capsys)
    assert code == 2
    assert fragment in _one_error_line(err)
    assert list(tmp_path.iterdir()) == []


def test_png_output_refused(tmp_path, capsys):
    code, _, err = run(["draw", BRACKET, "-o", tmp_path / "x.png"], capsys)
    assert code == 2 and "svg" in _one_error_line(err)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("where", ["missing-dir", "file-as-dir"])
def test_unwritable_output_exit_2(where, tmp_path, capsys):
    if where == "missing-dir":
        out = tmp_path / "no" / "such" / "x.svg"
    else:
        (tmp_path / "plain").write_text("a file")
        out = tmp_path / "plain" / "x.svg"
    code, _, err = run(["draw", BRACKET, "-o", out], capsys)
    assert code == 2
    _one_error_line(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ([] if where == "missing-dir" else ["plain"])


def test_output_required(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["draw", str(BRACKET)])
    assert exc.value.code == 2
    _one_error_line(capsys.readouterr().err)


def test_illustrate_entry_point_draws(tmp_path):
    """The installed `illustrate` script, end to end in a process of its own."""
    out = tmp_path / "b.svg"
    exe = Path(sys.executable).with_name("illustrate")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "illustrator.cli"]
    proc = subprocess.run([*cmd, "draw", str(BRACKET), "-o", str(out), "--view", "right"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert read_svg(out).select("visible")
    proc = subprocess.run([*cmd, "draw", "nothing.step", "-o", str(out)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
