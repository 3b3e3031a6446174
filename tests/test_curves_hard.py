"""The hard curve/curve cases of tests/data/curves_hard.json, one harness.

Each case is also run with P and Q swapped and with either curve reversed, its expected
answer transformed accordingly (swap: (s, t) -> (t, s); reversing P: s -> 1 - s), so every
case checks the symmetry of the kernel as well.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import illustrator
from illustrator.bench.curve_reference import MpCurve, distance

# A reported point must lie on both curves within rounding: |P(s) - Q(t)| in high
# precision, for curves of size about 1 (all the cases are).
POINT_DISTANCE = 1e-13

CASES = json.loads((Path(__file__).parent / "data" / "curves_hard.json").read_text())["cases"]
VARIANTS = ("as given", "swapped", "P reversed", "Q reversed")


def _variant(case: dict, variant: str):
    """P, Q, expected points [(s, t, tangent, tol)] and overlaps [(s0, s1, t0, t1, tol)]."""
    P, Q = np.array(case["P"], float), np.array(case["Q"], float)
    points = [(p["s"], p["t"], p["tangent"], p["tol"]) for p in case["points"]]
    overlaps = [(*o["s"], *o["t"], o["tol"]) for o in case["overlaps"]]
    if variant == "swapped":
        P, Q = Q, P
        points = [(t, s, tan, tol) for s, t, tan, tol in points]
        overlaps = [(t0, t1, s0, s1, tol) for s0, s1, t0, t1, tol in overlaps]
    elif variant == "P reversed":
        P = P[::-1]
        points = [(1 - s, t, tan, tol) for s, t, tan, tol in points]
        overlaps = [(1 - s0, 1 - s1, t0, t1, tol) for s0, s1, t0, t1, tol in overlaps]
    elif variant == "Q reversed":
        Q = Q[::-1]
        points = [(s, 1 - t, tan, tol) for s, t, tan, tol in points]
        overlaps = [(s0, s1, 1 - t0, 1 - t1, tol) for s0, s1, t0, t1, tol in overlaps]
    # The contract orders an overlap's ends by s.
    overlaps = [(s1, s0, t1, t0, tol) if s1 < s0 else (s0, s1, t0, t1, tol)
                for s0, s1, t0, t1, tol in overlaps]
    return P, Q, sorted(points), overlaps


def _params():
    for case_ in CASES:
        for variant in VARIANTS:
            marks = []
            failure = case_.get("kernel_failure")
            if failure and variant in failure["variants"]:
                marks.append(pytest.mark.xfail(reason=failure["reason"], strict=True))
            yield pytest.param(case_, variant, id=f"{case_['name']} / {variant}", marks=marks)


@pytest.mark.parametrize("case, variant", list(_params()))
def test_hard_case(case, variant):
    P, Q, points, overlaps = _variant(case, variant)
    got = illustrator.intersect_curves(P, Q)
    found = [(float(s), float(t), bool(tan)) for s, t, tan in zip(got.s, got.t, got.tangent)]
    context = f"{case['note']}\nexpected points {points}\ngot {found}, overlaps {got.overlaps.tolist()}"

    assert len(found) == len(points), context
    for (s, t, tangent, tol), (gs, gt, gtan) in zip(points, sorted(found)):
        assert abs(gs - s) <= tol and abs(gt - t) <= tol, context
        if tangent is not None:
            assert gtan == tangent, context
    mp, mq = MpCurve(P), MpCurve(Q)
    for gs, gt, _ in found:
        assert distance(mp, mq, gs, gt) <= POINT_DISTANCE, context

    assert len(got.overlaps) == len(overlaps), context
    for (s0, s1, t0, t1, tol), ((gs0, gs1), (gt0, gt1)) in zip(sorted(overlaps),
                                                               sorted(got.overlaps.tolist())):
        if case.get("orientation_free"):
            # Both curves are one point: every pairing of their ends is the same overlap.
            t0, t1, gt0, gt1 = min(t0, t1), max(t0, t1), min(gt0, gt1), max(gt0, gt1)
        assert np.max(np.abs(np.array([gs0 - s0, gs1 - s1, gt0 - t0, gt1 - t1]))) <= tol, context
