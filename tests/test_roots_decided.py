"""The roots decided by the coefficients' signs alone (roots.hpp, sign_decided_roots),
which point_on_curve asks before clipping: where they decide, they are the roots Bézier
clipping finds (bernstein_roots through roots_batch), to rounding.

The polynomials are those of a drawing's end-point tests, X - p_x W of a curve and the
end point p of another: curves sharing an end (the coefficient at that end within
rounding of zero, or exactly zero on axis-aligned edges), a point inside the curve's
range, and random polynomials of every sign pattern."""

from __future__ import annotations

import numpy as np
import pytest

from illustrator import _kernel, roots_batch

# Roots agree to this (in the parameter): both are found to rounding, and a root at an
# end within rounding of zero is known only to about its coefficient's noise over the
# slope there.
SAME_ROOT = 1e-12
# Clipping merges roots closer than this into one.
MERGE = 1e-13


def _clipped(coeffs: np.ndarray) -> list[np.ndarray]:
    found, counts, _ = roots_batch(coeffs, tol=MERGE)
    return [found[i, :counts[i]] for i in range(len(coeffs))]


def _decided(coeffs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return _kernel.sign_decided_roots(np.ascontiguousarray(coeffs, dtype=np.float64))


def _agree(coeffs: np.ndarray) -> int:
    """Assert agreement where decided; return how many were decided."""
    roots, counts = _decided(coeffs)
    clipped = _clipped(coeffs)
    for i in np.flatnonzero(counts >= 0):
        mine = roots[i, :counts[i]]
        assert len(mine) == len(clipped[i]), (coeffs[i].tolist(), mine, clipped[i])
        np.testing.assert_allclose(mine, clipped[i], rtol=0, atol=SAME_ROOT, err_msg=str(coeffs[i].tolist()))
    return int(np.count_nonzero(counts >= 0))


def _end_point_polynomials(rng, degree: int, count: int, offset: float) -> np.ndarray:
    """X - p_x W of random rational curves of the degree and p one of their end points
    moved by `offset` (relative) along x: the end-point tests of curves that meet."""
    x = rng.uniform(-5, 5, (count, degree + 1))
    w = rng.uniform(0.5, 1.5, (count, degree + 1))
    w[:, [0, -1]] = 1.0
    end = rng.integers(0, 2, count) * degree
    px = x[np.arange(count), end] * (1 + offset * rng.uniform(-1, 1, count))
    return x * w - px[:, None] * w


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
@pytest.mark.parametrize("offset", [0.0, 1e-16, 1e-9])
def test_shared_ends_are_decided_and_agree(degree, offset):
    rng = np.random.default_rng(10 * degree + int(offset > 0))
    coeffs = _end_point_polynomials(rng, degree, 2000, offset)
    decided = _agree(coeffs)
    # The fast path is taken, not only checked: random curves of high degree wiggle
    # (several sign changes: left to clipping), low ones are mostly monotone.
    assert decided >= (0.8 if degree <= 2 else 0.3) * len(coeffs)


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 6])
def test_random_sign_patterns_agree(degree):
    rng = np.random.default_rng(degree)
    coeffs = rng.uniform(-1, 1, (3000, degree + 1)) * 10.0 ** rng.integers(-3, 3, (3000, 1))
    # Ends within rounding of zero, exactly zero, and both.
    coeffs[::5, 0] *= 1e-17
    coeffs[1::5, -1] = 0.0
    coeffs[2::7, 0] = 0.0
    coeffs[3::11, :2] = 0.0
    coeffs = coeffs[np.any(coeffs != 0.0, axis=1)]  # the zero polynomial is an error
    assert _agree(coeffs) > 0


# Cases met in drawings (curve-pair end-point tests on KiCad and NIST parts): a folded arc
# (a quarter circle seen edge on) ending at a line's end with its last two control
# points equal, so that its coordinate has a double root at the end split by rounding;
# an end within rounding of zero beside an exact zero; a root at the end of a line.
HARD = [
    [-0.03, 7.8e-17, 0.0],
    [-0.03, 0.0, 0.0],
    [0.0, 0.0, -0.03, 0.02],
    [-4.126801946, -3.1493898, 6.97e-09],
    [1e-17, -2.0, -3.0, -1.0],
    [0.0, 1.0],
    [1.0, 0.0],
    [-2.0, 2.0],
]


@pytest.mark.parametrize("coeffs", HARD, ids=[f"hard{i}" for i in range(len(HARD))])
def test_hard_cases_agree(coeffs):
    assert _agree(np.array([coeffs])) == 1


def test_undecided_patterns_are_left_to_clipping():
    """Two sign changes (two roots or none), or both ends in the noise: not decided."""
    roots, counts = _decided(np.array([[1.0, -1.0, 1.0], [1e-18, 1.0, 1e-18], [0.0, 0.0, 0.0]]))
    assert counts.tolist() == [-1, -1, -1]
