"""Symmetries of curve/curve intersection: swapping P and Q swaps s and t; reversing a
curve's control points maps its parameter u to 1 - u. Exercised on random pairs (crossings)
and on exactly tangent pairs (touches)."""

from __future__ import annotations

import numpy as np
import pytest

import illustrator
from illustrator.bench.curve_cases import random_pairs, tangent_pairs
from illustrator.bench.curve_truth import same_intersections

# Both sides of a symmetry are computed to nearly full precision, so they agree far better
# than the agreement asked of OCC; a touch is defined only to ~sqrt(eps).
CROSSING_AGREEMENT = 1e-13
TOUCH_AGREEMENT = 1e-7


def _variants(P, Q):
    """(name, P', Q', map from the variant's (s, t) back to the original's)."""
    return [
        ("swapped", Q, P, lambda s, t: (t, s)),
        ("P reversed", P[::-1], Q, lambda s, t: (1 - s, t)),
        ("Q reversed", P, Q[::-1], lambda s, t: (s, 1 - t)),
        ("both reversed and swapped", Q[::-1], P[::-1], lambda s, t: (1 - t, 1 - s)),
    ]


def _check_symmetries(P, Q, agreement):
    base = illustrator.intersect_curves(P, Q)
    points = np.stack([base.s, base.t], axis=1)
    flags = dict(zip(map(tuple, points), base.tangent))
    for name, Pv, Qv, back in _variants(P, Q):
        got = illustrator.intersect_curves(Pv, Qv)
        mapped = np.array([back(s, t) for s, t in zip(got.s, got.t)]).reshape(-1, 2)
        context = f"{name}: P = {P.tolist()}, Q = {Q.tolist()}\n" \
                  f"original {points.tolist()}\nmapped back {mapped.tolist()}"
        assert same_intersections(points, mapped, agreement), context
        order = np.lexsort(mapped.T[::-1])
        assert [bool(flags[tuple(points[i])]) for i in np.lexsort(points.T[::-1])] == \
               got.tangent[order].tolist(), context


@pytest.mark.parametrize("degree, rational, n, seed", [(3, False, 300, 201), (2, True, 100, 202),
                                                        (3, True, 100, 203)])
def test_random_pairs_are_symmetric(degree, rational, n, seed):
    P, Q = random_pairs(n, degree, degree, rational, seed)
    for k in range(n):
        _check_symmetries(P[k], Q[k], CROSSING_AGREEMENT)


def test_touching_pairs_are_symmetric():
    P, Q, _ = tangent_pairs(50, seed=204)
    for k in range(len(P)):
        _check_symmetries(P[k], Q[k], TOUCH_AGREEMENT)
