"""Roots of random polynomials against the exact/mpmath oracle: nothing missed, nothing
spurious, every simple root within 1e-12 of the interval length."""

import numpy as np
import pytest

import illustrator
from illustrator.bench import oracles
from illustrator.bench.polynomials import random_set

# What the docstring promises for simple roots at the default tolerance, relative to
# the interval length.
ROOT_TOLERANCE = 1e-12
# A root near x cannot be returned closer than the spacing of doubles there; the
# mapping lo + (hi - lo) t adds a few of those.
REPRESENTATION_ULPS = 4

CHUNKS = 20          # test items, so that pytest-xdist spreads the work
PER_CHUNK = 50       # 20 x 50 = 1000 polynomials
DEGREES = range(2, 21)


@pytest.mark.parametrize("seed", range(CHUNKS))
def test_random_polynomials_match_oracle(seed):
    for p in random_set(seed, PER_CHUNK, DEGREES):
        expected = oracles.real_roots(p.coeffs, p.lo, p.hi)
        assert all(r.multiplicity == 1 for r in expected), "random set should be simple"
        found = illustrator.roots(p.coeffs, p.lo, p.hi)
        where = f"seed {seed}, degree {p.degree} on [{p.lo}, {p.hi}]: {p.coeffs}"
        assert len(found) == len(expected), f"{where}: found {found}, expected {expected}"
        assert np.all(np.diff(found) > 0), where
        for x, r in zip(found, expected):
            allowed = ROOT_TOLERANCE * (p.hi - p.lo) + REPRESENTATION_ULPS * np.spacing(abs(x))
            assert abs(x - r.x) <= allowed, f"{where}: root {x} vs {r.x}"
        smallest = illustrator.roots(p.coeffs, p.lo, p.hi, smallest=True)
        np.testing.assert_array_equal(smallest, found[:1], err_msg=where)
