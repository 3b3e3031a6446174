"""roots_batch gives, row by row, what roots gives one polynomial at a time, also for
batches large enough to run on several threads."""

import numpy as np
import pytest

import illustrator
from illustrator.bench.polynomials import random_from_roots

# parallel.hpp starts threads from 64 items per thread; 10^4 rows use every core.
LARGE = 10_000


def batch(count, degree, seed):
    rng = np.random.default_rng(seed)
    return np.array([random_from_roots(rng, degree) for _ in range(count)])


@pytest.mark.parametrize("smallest", [False, True])
def test_large_batch_equals_single_calls(smallest):
    coeffs = batch(LARGE, 6, seed=11)
    rng = np.random.default_rng(12)
    lo = rng.uniform(-2, 2, LARGE)
    hi = lo + rng.uniform(0.1, 3, LARGE)
    found, counts, iterations = illustrator.roots_batch(coeffs, lo, hi, smallest=smallest)
    assert found.shape == (LARGE, 6) and counts.shape == iterations.shape == (LARGE,)
    assert np.all(iterations > 0)
    for i in range(LARGE):
        single = illustrator.roots(coeffs[i], lo[i], hi[i], smallest=smallest)
        np.testing.assert_array_equal(found[i, : counts[i]], single, err_msg=f"row {i}")
        assert np.all(np.isnan(found[i, counts[i]:]))


def test_per_row_tolerance_is_used():
    coeffs = batch(200, 5, seed=13)
    _, _, coarse = illustrator.roots_batch(coeffs, tol=np.full(200, 1e-3))
    _, _, fine = illustrator.roots_batch(coeffs, tol=np.full(200, 1e-14))
    assert coarse.sum() < fine.sum()


def test_error_names_the_polynomial():
    coeffs = batch(300, 3, seed=14)
    coeffs[217] = 0.0
    with pytest.raises(illustrator.ZeroPolynomialError, match="polynomial 217"):
        illustrator.roots_batch(coeffs)
