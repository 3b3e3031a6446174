"""The OCC oracle itself, on answers known in closed form: it must convert our control
points (weights included) faithfully before it can judge anything."""

from __future__ import annotations

import numpy as np

from illustrator.bench.occ_oracle import occ_intersect_curves

EXACT = 1e-14
C = np.sqrt(0.5)
QUARTER_ARC = [[1.0, 0.0, 1.0], [C, C, C], [0.0, 1.0, 1.0]]  # unit circle, 0 to 90 degrees


def test_crossing_lines():
    got = occ_intersect_curves([[0, 0], [1, 1]], [[0, 1], [1, 0]])
    assert np.allclose(got.s, [0.5], atol=EXACT) and np.allclose(got.t, [0.5], atol=EXACT)
    assert not got.tangent.any() and len(got.overlaps) == 0 and got.seconds > 0


def test_weights_reach_occ():
    # The arc is symmetric about the diagonal, so it crosses y = x at s = 1/2, at
    # (sqrt(2)/2, sqrt(2)/2): t = sqrt(2)/2 on the diagonal from (0, 0) to (1, 1). Without
    # the weights the curve would be a parabola crossing at (3/4, 3/4).
    got = occ_intersect_curves(QUARTER_ARC, [[0, 0], [1, 1]])
    assert np.allclose(got.s, [0.5], atol=EXACT) and np.allclose(got.t, [C], atol=EXACT)


def test_homogeneous_scale_does_not_matter():
    scaled = (3.0 * np.array(QUARTER_ARC)).tolist()
    a = occ_intersect_curves(QUARTER_ARC, [[0, 0], [1, 1]])
    b = occ_intersect_curves(scaled, [[0, 0], [1, 1]])
    assert np.allclose(a.s, b.s, atol=EXACT) and np.allclose(a.t, b.t, atol=EXACT)


def test_reversed_copy_is_an_opposite_overlap():
    # A segment, not a cubic: OCC 7.9 itself gets some reversed cubics wrong (for
    # (0,0), (1/4,1), (3/4,-1/2), (1,1/2) it reports 4 points and a partial overlap).
    segment = np.array([[0.0, 0.0], [1.0, 1.0]])
    got = occ_intersect_curves(segment, segment[::-1])
    assert len(got) == 0 and got.overlaps.shape == (1, 2, 2)
    assert np.allclose(got.overlaps[0], [[0, 1], [1, 0]], atol=1e-12)
