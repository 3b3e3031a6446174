"""intersect_curves against OpenCASCADE on random pairs, with mpmath as the referee.

Where our points and OCC's agree (same count, one-to-one, both parameters within
``PARAMETER_AGREEMENT``, same tangent flags), the pair passes. Where they do not, neither
is believed: the true intersections are decided by polishing both methods' candidates
and a fine polyline's at 50 digits (``curve_truth.true_intersections``), and ours must
match them. Every ``REFEREE_EVERY``-th pair is refereed even when both agree, in case
both miss the same point. Run with ``-rP`` to see how often OCC was wrong.
"""

from __future__ import annotations

import numpy as np
import pytest

import illustrator
from illustrator.bench.curve_cases import random_pairs
from illustrator.bench.curve_reference import MpCurve, crossing_sine
from illustrator.bench.curve_truth import (PARAMETER_AGREEMENT, parameter_distance,
                                           same_intersections, true_intersections)
from illustrator.bench.occ_oracle import occ_intersect_curves

REFEREE_EVERY = 50
# A crossing whose tangents make an angle with a sine above this is no touch: our flag
# must say so. (Random pairs have none below it; closer to parallel, the flag may go
# either way.)
CLEARLY_CROSSING_SINE = 1e-5

FAMILIES = [
    # name, pairs, degree of P, degree of Q, rational, seed
    ("random cubic pairs", 5000, 3, 3, False, 101),
    ("rational quadratic pairs", 1000, 2, 2, True, 102),
    ("rational cubic pairs", 1000, 3, 3, True, 103),
    ("rational quadratic against rational cubic", 500, 2, 3, True, 104),
]


def _points(result) -> np.ndarray:
    return np.stack([result.s, result.t], axis=1)


@pytest.mark.parametrize("name, n, degree_p, degree_q, rational, seed", FAMILIES,
                         ids=[f[0] for f in FAMILIES])
def test_random_pairs_agree_with_occ_or_mpmath(name, n, degree_p, degree_q, rational, seed):
    P, Q = random_pairs(n, degree_p, degree_q, rational, seed)
    agreed, worst_difference, occ_wrong, refereed = 0, 0.0, [], 0
    for k in range(n):
        ours = illustrator.intersect_curves(P[k], Q[k])
        occ = occ_intersect_curves(P[k], Q[k])
        a, b = _points(ours), _points(occ)
        agree = (same_intersections(a, b) and not len(ours.overlaps) and not len(occ.overlaps)
                 and np.array_equal(ours.tangent, occ.tangent))
        if agree:
            agreed += 1
            worst_difference = max(worst_difference, parameter_distance(a, b))
        if agree and k % REFEREE_EVERY:
            continue
        refereed += 1
        truth = true_intersections(P[k], Q[k], np.concatenate([a, b]))
        context = f"{name}, pair {k}:\nP = {P[k].tolist()}\nQ = {Q[k].tolist()}\n" \
                  f"ours {a.tolist()} tangent {ours.tangent.tolist()}\nOCC {b.tolist()}\n" \
                  f"mpmath {truth.tolist()}"
        assert same_intersections(a, truth), context
        assert len(ours.overlaps) == 0, context
        mp, mq = MpCurve(P[k]), MpCurve(Q[k])
        for (s, t), tangent in zip(a, ours.tangent):
            if crossing_sine(mp, mq, s, t) > CLEARLY_CROSSING_SINE:
                assert not tangent, context
        if not agree:
            occ_wrong.append((k, len(b) - len(truth), parameter_distance(b, truth)))
    print(f"{name}: {agreed} of {n} pairs agreed with OCC (worst parameter difference "
          f"{worst_difference:.2e}); {refereed} refereed by mpmath; OCC wrong on "
          f"{len(occ_wrong)}" + "".join(
              f"; pair {k}: {extra:+d} points, off by {off:.2g}" for k, extra, off in occ_wrong))
    assert worst_difference <= PARAMETER_AGREEMENT
