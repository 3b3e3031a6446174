"""Exact touches (a line tangent to a cubic, a double root of exact binary data, from
``curve_cases.tangent_pairs``): one tangent point each, at the known parameters, on both
curves."""

from __future__ import annotations

import illustrator
from illustrator.bench.curve_cases import tangent_pairs
from illustrator.bench.curve_reference import MpCurve, distance

# A touch's position is defined only to ~sqrt(eps) by double data.
TOUCH_PARAMETER = 1e-7
# The kernel refines a touch to where the curves are closest: here, exactly on both.
POINT_DISTANCE = 1e-13


def test_exact_touches_are_found_once():
    P, Q, touch = tangent_pairs(500, seed=204)
    wrong = []
    for k in range(len(P)):
        got = illustrator.intersect_curves(P[k], Q[k])
        s, t = touch[k]
        ok = (len(got) == 1 and bool(got.tangent[0]) and abs(got.s[0] - s) <= TOUCH_PARAMETER
              and abs(got.t[0] - t) <= TOUCH_PARAMETER
              and distance(MpCurve(P[k]), MpCurve(Q[k]), got.s[0], got.t[0]) <= POINT_DISTANCE)
        if not ok:
            wrong.append((k, got.s.tolist(), got.t.tolist(), got.tangent.tolist()))
    assert not wrong, f"{len(wrong)} of {len(P)} touches wrong: {wrong}"
