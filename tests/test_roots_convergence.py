"""Bezier clipping converges quadratically at simple roots: few iterations, and going
from 6 to 12 correct digits costs about one more step."""

import numpy as np

import illustrator
from illustrator.bench.polynomials import from_factors, rounded

# Measured on 1500 random cubics with one simple root in [0, 1]: median 6, 90th
# percentile 8, max 11 clipping steps at tol 1e-12. Linear convergence at the seed's 20%
# shrink would need over 100 steps, and bisection 40.
MEDIAN_STEPS_PER_ROOT = 8
MAX_STEPS_PER_ROOT = 12
# From tol 1e-6 to 1e-12: quadratic convergence doubles the digits per step.
EXTRA_STEPS_FOR_SIX_DIGITS = 2


def cubics_with_one_root(count, seed=5):
    rng = np.random.default_rng(seed)
    return np.array([rounded(from_factors([rng.uniform(0, 1)],
                                          [(rng.uniform(0, 1), rng.uniform(0.1, 1))]))
                     for _ in range(count)])


def test_cubic_simple_root_takes_few_steps():
    coeffs = cubics_with_one_root(500)
    _, counts, iterations = illustrator.roots_batch(coeffs, tol=1e-12)
    assert np.all(counts == 1)
    assert np.median(iterations) <= MEDIAN_STEPS_PER_ROOT
    assert iterations.max() <= MAX_STEPS_PER_ROOT


def test_six_more_digits_cost_about_one_step():
    coeffs = cubics_with_one_root(500, seed=6)
    _, _, coarse = illustrator.roots_batch(coeffs, tol=1e-6)
    _, _, fine = illustrator.roots_batch(coeffs, tol=1e-12)
    assert np.all(fine - coarse <= EXTRA_STEPS_FOR_SIX_DIGITS)
