"""Bad input to intersect_curves: a ValueError subclass naming what is wrong."""

from __future__ import annotations

import numpy as np
import pytest

import illustrator

LINE = np.array([[0.0, 0.0], [1.0, 1.0]])

BAD_INPUT = [
    # id, control points, error class, words the message must contain
    ("flat array", [0.0, 1.0, 2.0], illustrator.InvalidInputError, "shape"),
    ("four columns", np.zeros((3, 4)), illustrator.InvalidInputError, "shape"),
    ("three dimensions", np.zeros((2, 2, 2)), illustrator.InvalidInputError, "shape"),
    ("no control points", np.zeros((0, 2)), illustrator.InvalidInputError, "shape"),
    ("one control point (degree 0)", [[0.5, 0.5]], illustrator.InvalidInputError,
     "2 control points"),
    ("NaN coordinate", [[0.0, np.nan], [1.0, 1.0]], illustrator.InvalidInputError, "NaN"),
    ("infinite coordinate", [[0.0, 0.0], [np.inf, 1.0]], illustrator.InvalidInputError,
     "infinite"),
    ("infinite homogeneous coordinate", [[0.0, 0.0, 1.0], [1.0, -np.inf, 1.0]],
     illustrator.InvalidInputError, "infinite"),
    ("zero weight", [[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]], illustrator.InvalidInputError,
     "weight"),
    ("negative weight", [[0.0, 0.0, 1.0], [-0.5, 0.5, -0.5], [1.0, 1.0, 1.0]],
     illustrator.InvalidInputError, "weight"),
    ("NaN weight", [[0.0, 0.0, 1.0], [1.0, 1.0, np.nan]], illustrator.InvalidInputError, "NaN"),
    ("degree 65", np.random.default_rng(0).random((66, 2)), illustrator.DegreeTooHighError,
     "64"),
]


@pytest.mark.parametrize("points, error, words", [b[1:] for b in BAD_INPUT],
                         ids=[b[0] for b in BAD_INPUT])
@pytest.mark.parametrize("which", ["P", "Q"])
def test_bad_curve_raises(points, error, words, which):
    args = (points, LINE) if which == "P" else (LINE, points)
    with pytest.raises(error, match=words) as raised:
        illustrator.intersect_curves(*args)
    assert isinstance(raised.value, ValueError)
    assert f"{which}:" in str(raised.value), "the message names the bad curve"


@pytest.mark.parametrize("tol", [0.0, -1e-12, np.nan])
def test_non_positive_tolerance_raises(tol):
    with pytest.raises(illustrator.InvalidInputError, match="tol"):
        illustrator.intersect_curves(LINE, LINE[::-1], tol=tol)


def test_highest_degree_is_accepted():
    # The anti-diagonal written with degree 64 (control points k/64 along it, exact), so
    # x(s) = s: it crosses the diagonal once, at s = t = 1/2.
    x = np.arange(illustrator.MAX_DEGREE + 1) / illustrator.MAX_DEGREE
    got = illustrator.intersect_curves(np.stack([x, 1.0 - x], axis=1), LINE)
    assert len(got) == 1 and not got.tangent[0]
    assert abs(got.s[0] - 0.5) <= 1e-12 and abs(got.t[0] - 0.5) <= 1e-12
