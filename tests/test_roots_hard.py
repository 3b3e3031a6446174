"""The hard root cases of data/roots_hard.json, run by one harness.

Each case holds exactly representable Bernstein coefficients, an interval, the roots the
solver must report (the oracle's roots of those coefficients plus documented touching
points, made by data/make_roots_hard.py) and a tolerance relative to the interval."""

import json
from pathlib import Path

import mpmath
import numpy as np
import pytest

import illustrator

CASES = json.loads((Path(__file__).parent / "data" / "roots_hard.json").read_text())


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_hard_case(case):
    found = illustrator.roots(case["coeffs"], case["lo"], case["hi"])
    expected = [mpmath.mpf(x) for x in case["roots"]]
    allowed = case["tol"] * (case["hi"] - case["lo"])
    assert len(found) == len(expected), f"{case['note']}: found {found}, expected {case['roots']}"
    for x, e in zip(found, expected):
        assert abs(x - e) <= allowed, f"{case['note']}: root {x!r} vs {mpmath.nstr(e, 20)}"


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_smallest_is_first_root(case):
    every = illustrator.roots(case["coeffs"], case["lo"], case["hi"])
    first = illustrator.roots(case["coeffs"], case["lo"], case["hi"], smallest=True)
    np.testing.assert_array_equal(first, every[:1])


def test_cases_are_exact_doubles():
    # JSON keeps a double exactly (shortest round-trip repr); this catches hand edits
    # that introduce non-finite or non-numeric coefficients.
    for case in CASES:
        assert all(isinstance(v, (int, float)) and np.isfinite(v) for v in case["coeffs"])
