"""Inputs that have no finite answer or are not polynomials: clear errors, not results."""

import numpy as np
import pytest

import illustrator


def test_zero_polynomial():
    with pytest.raises(illustrator.ZeroPolynomialError, match="all coefficients are zero"):
        illustrator.roots([0.0, 0.0, 0.0])


def test_constant_has_no_roots():
    assert illustrator.roots([3.0]).shape == (0,)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coefficient(bad):
    with pytest.raises(ValueError, match="NaN or infinite"):
        illustrator.roots([1.0, bad, -1.0])


def test_degree_above_limit():
    with pytest.raises(illustrator.DegreeTooHighError, match=str(illustrator.MAX_DEGREE)):
        illustrator.roots(np.ones(illustrator.MAX_DEGREE + 2))


def test_degree_at_limit_works():
    c = np.ones(illustrator.MAX_DEGREE + 1)
    c[0] = -1.0
    assert len(illustrator.roots(c)) == 1


@pytest.mark.parametrize("lo, hi", [(1.0, 1.0), (2.0, 1.0), (0.0, np.inf), (np.nan, 1.0)])
def test_bad_interval(lo, hi):
    with pytest.raises(illustrator.InvalidInputError, match="finite lo < hi"):
        illustrator.roots([1.0, -1.0], lo, hi)


@pytest.mark.parametrize("tol", [0.0, -1e-9])
def test_bad_tolerance(tol):
    with pytest.raises(illustrator.InvalidInputError, match="tol must be positive"):
        illustrator.roots([1.0, -1.0], tol=tol)


def test_tolerance_below_double_resolution_still_converges():
    # A tol smaller than the spacing of doubles cannot be met; the solver stops at the
    # resolution of t instead of running into its iteration cap (it used to, on touches).
    assert illustrator.roots([1.0, -1.0, 1.0], tol=1e-300).tolist() == [0.5]
    np.testing.assert_allclose(illustrator.roots([-1.0, 2.0, -1.0], tol=1e-300),
                               [0.5 - 0.5 / np.sqrt(3), 0.5 + 0.5 / np.sqrt(3)], rtol=0, atol=1e-16)
