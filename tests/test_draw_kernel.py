"""The drawing's kernel calls against plain references: the box sweep against all pairs,
mixed-degree curve pairs against the batched same-degree call, and the silhouette fit
ending within its bounds on a contour at rounding level."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from illustrator import _kernel
from illustrator.lines import EDGE, Lines
from illustrator.scene import Face, ParameterMap, Patch, Scene
from illustrator.silhouettes import silhouette_segments
from illustrator.view import View


def test_box_pairs_are_all_meeting_pairs():
    rng = np.random.default_rng(5)
    lo = rng.uniform(0, 10, (400, 2))
    boxes = np.concatenate([lo, lo + rng.uniform(0, 1.5, (400, 2))], axis=1)
    margin = 0.05
    found = {tuple(sorted(p)) for p in _kernel.box_pairs(boxes, margin).tolist()}
    meet = lambda a, b: (a[0] <= b[2] + margin and b[0] <= a[2] + margin and  # noqa: E731
                         a[1] <= b[3] + margin and b[1] <= a[3] + margin)
    expected = {(i, j) for i in range(len(boxes)) for j in range(i + 1, len(boxes)) if meet(boxes[i], boxes[j])}
    assert found == expected
    assert len(_kernel.box_pairs(boxes, margin)) == len(expected)  # each pair once


def test_box_pairs_reject_non_finite_boxes():
    boxes = np.array([[0.0, 0.0, 1.0, 1.0], [0.0, np.nan, 1.0, 1.0]])
    with pytest.raises(ValueError, match="box 1"):
        _kernel.box_pairs(boxes, 0.0)


def random_curve(rng, degree):
    points = rng.uniform(-1, 1, (degree + 1, 2))
    w = rng.uniform(0.5, 2.0, degree + 1) if degree > 1 else np.ones(degree + 1)
    return np.column_stack([points * w[:, None], w])


def test_mixed_degree_pairs_agree_with_batched_pairs():
    rng = np.random.default_rng(11)
    curves = [random_curve(rng, d) for d in rng.integers(1, 5, 60)]
    sizes = np.array([len(c) for c in curves], dtype=np.int64)
    first = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    points = np.concatenate(curves)
    pairs = np.array([(i, j) for i in range(len(curves)) for j in range(i + 1, len(curves))], dtype=np.int64)
    point_pair, st, overlap_pair, _, status = _kernel.intersect_curve_pairs(points, first, sizes, pairs, 1e-12, 20000)
    assert not np.any(status)
    assert len(overlap_pair) == 0
    for k, (i, j) in enumerate(pairs):
        s, t, *_ = _kernel.intersect_curves_batch(curves[i][None], curves[j][None], np.array([1e-12]), 20000)
        mine = st[point_pair == k]
        assert len(mine) == len(s), (i, j)
        np.testing.assert_allclose(mine[:, 0], s, atol=1e-12)
        np.testing.assert_allclose(mine[:, 1], t, atol=1e-12)


def test_silhouette_fit_ends_on_a_contour_at_rounding_level():
    """Two small B-spline faces whose contour from the top is at rounding level
    (tests/data/make_silhouette_noise.py): the Hermite fit must stop where halving does
    not reduce its error, rather than halve without end (1.2e5 cubics from these two
    faces before; now at most 2^3 per traced step where it stalls, 168 here)."""
    case = json.loads((Path(__file__).parent / "data" / "silhouette_noise.json").read_text())
    identity = ParameterMap(0.0, 1.0)
    faces = [Face([Patch(np.array(H), identity, identity) for H in patches], [], "bspline", 0)
             for patches in case["faces"]]
    scene = Scene(faces=faces)
    found = silhouette_segments(scene, View.named(case["view"]), case["tolerance"])
    assert len(found.lines) <= 400
    assert found.over_tolerance <= 400


def test_curves_within_coincident_distance_are_one_overlap():
    """Two cubics 1e-8 of their size apart (the top and bottom edges of a wall seen from
    above, placed within the model's tolerance): clipped as distinct curves they take
    4e4 steps and run out of them; with a coincident distance above their gap they are
    one overlap, found from their end points, and not with one below it."""
    P = np.array([[0.0, 0.0, 1.0], [1.0, 2.0, 1.0], [2.0, -1.0, 1.0], [3.0, 1.0, 1.0]])
    gap = 1e-8 * 3.0
    Q = P[::-1] + np.array([0.0, gap, 0.0])
    points = np.concatenate([P, Q])
    first, sizes = np.array([0, 4], dtype=np.int64), np.array([4, 4], dtype=np.int64)
    pairs = np.array([[0, 1]], dtype=np.int64)
    _, _, _, _, status = _kernel.intersect_curve_pairs(points, first, sizes, pairs, 1e-12, 20000)
    assert status[0] != 0
    _, _, overlap_pair, ov, status = _kernel.intersect_curve_pairs(points, first, sizes, pairs, 1e-12, 20000,
                                                                   10 * gap)
    assert status[0] == 0
    assert len(overlap_pair) == 1
    np.testing.assert_allclose(ov[0], [0.0, 1.0, 1.0, 0.0], atol=1e-6)
    _, _, overlap_pair, _, _ = _kernel.intersect_curve_pairs(points, first, sizes, pairs, 1e-12, 20000,
                                                             0.1 * gap)
    assert len(overlap_pair) == 0


def test_overlap_between_an_exact_and_a_near_end_point():
    """Q starts exactly on P and runs past P's start, which lies 1e-9 off Q: the overlap
    is bounded by one exact end-point hit and one within the coincident distance (the
    near hit, found first, must survive the exact hit's deduplication)."""
    x = np.linspace(0.0, 1.0, 4)
    P = np.column_stack([x, np.zeros(4), np.ones(4)])
    x = np.linspace(0.9, -0.1, 4)
    Q = np.column_stack([x, 1e-9 * (0.9 - x), np.ones(4)])
    points = np.concatenate([P, Q])
    first, sizes = np.array([0, 4], dtype=np.int64), np.array([4, 4], dtype=np.int64)
    _, _, overlap_pair, ov, status = _kernel.intersect_curve_pairs(
        points, first, sizes, np.array([[0, 1]], dtype=np.int64), 1e-12, 20000, 1e-6)
    assert status[0] == 0
    assert len(overlap_pair) == 1
    np.testing.assert_allclose(ov[0], [0.0, 0.9, 0.9, 0.0], atol=1e-8)


@pytest.mark.parametrize("degrees", [10.0, 25.0])
def test_crossing_beside_a_narrow_joint_is_found(degrees):
    """P starts 0.9 coincident distances above Q's end and runs back over Q at a narrow
    angle, crossing it 0.9 d / tan(angle) from the joint: 5 coincident distances at 10
    degrees, 2 at 25. The ends meet within the coincident distance, but the curves' cones
    there lie apart by less than 30 degrees, so the kernel does not take the pair for a
    joint only (curve_intersect.hpp, step 0): that would leave out a crossing farther
    from the ends than the near-joint rule allows. The crossing is found exactly."""
    coincident = 1e-3
    angle = math.radians(degrees)
    rise = 0.9 * coincident
    Q = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]])
    P = np.array([[1.0, rise, 1.0], [1.0 - math.cos(angle), rise - math.sin(angle), 1.0]])
    points = np.concatenate([P, Q])
    first, sizes = np.array([0, 2], dtype=np.int64), np.array([2, 2], dtype=np.int64)
    _, st, _, _, status = _kernel.intersect_curve_pairs(points, first, sizes, np.array([[0, 1]], dtype=np.int64),
                                                        1e-12, 20000, coincident)
    assert status[0] == 0
    s = rise / math.sin(angle)  # P has unit length
    np.testing.assert_allclose(st, [[s, 1.0 - rise / math.tan(angle)]], atol=1e-12)


def _flat_curve(rng, coincident):
    """A curve lying along the x axis (an edge seen edge-on): 1 to 4 control points'
    x anywhere in [0, 1], so that it may turn back (a fold, as an arc seen edge-on at
    its extreme point), y on the axis or off it by up to twice the coincident distance."""
    degree = int(rng.integers(1, 5))
    x = rng.uniform(0.0, 1.0, degree + 1)
    y = np.zeros(degree + 1) if rng.uniform() < 0.5 else rng.uniform(-2, 2) * coincident * np.ones(degree + 1)
    w = rng.uniform(0.5, 2.0, degree + 1) if degree > 1 else np.ones(degree + 1)
    return np.column_stack([x * w, y * w, w])


def _stretch_distance(A, a0, a1, B, b0, b1):
    """The largest distance from a point of A on [a0, a1] to B on [b0, b1] (B dense)."""
    from illustrator.bench.line_distance import Polylines, distances_to
    from illustrator.path_pieces import evaluate

    a = evaluate(A, np.linspace(min(a0, a1), max(a0, a1), 200))
    b = evaluate(B, np.linspace(min(b0, b1), max(b0, b1), 4000))
    return float(distances_to(a, Polylines.of([b], 1.0)).max())


def test_overlaps_of_flat_curves_hold_both_ways():
    """Curves along one line (edges stacked along the view direction, arcs seen edge-on,
    folded ones among them): every overlap reported pairs two stretches each lying
    within the coincident distance of the other (sqrt(2) of it, as end points are
    accepted along a coordinate axis), whichever way the kernel confirmed it: at once
    for flat stretches, by samples otherwise. A curve that turns back can run beyond
    the other and back between the same two end points, on it one way only."""
    rng = np.random.default_rng(23)
    coincident = 1e-3
    reach = math.sqrt(2.0) * coincident + 1e-6  # the dense polyline of B is within 1e-6
    checked = 0
    for _ in range(300):
        P, Q = _flat_curve(rng, coincident), _flat_curve(rng, coincident)
        points = np.concatenate([P, Q])
        first, sizes = np.array([0, len(P)], dtype=np.int64), np.array([len(P), len(Q)], dtype=np.int64)
        _, _, _, ov, status = _kernel.intersect_curve_pairs(points, first, sizes, np.array([[0, 1]], dtype=np.int64),
                                                            1e-12, 20000, coincident)
        assert status[0] == 0
        for s0, s1, t0, t1 in ov:
            checked += 1
            assert _stretch_distance(P, s0, s1, Q, t0, t1) <= reach, (P.tolist(), Q.tolist(), (s0, s1, t0, t1))
            assert _stretch_distance(Q, t0, t1, P, s0, s1) <= reach, (P.tolist(), Q.tolist(), (s0, s1, t0, t1))
    assert checked >= 50


def test_small_angle_crossing_within_coincident_distance_is_exact():
    """Q is P turned by 2e-3 about P(1/2): near the crossing the two run within the
    coincident distance of each other, where clipping stops (what lies closer does not
    show) and Newton's method must still place the crossing exactly; their ends are
    farther apart than that distance, so it is no overlap."""
    P = np.array([[0.0, 0.0, 1.0], [1.0, 0.6, 1.0], [2.0, 0.9, 1.0], [3.0, 1.0, 1.0]])
    centre = np.array([1.5, 0.6875])  # P(1/2)
    angle = 2e-3
    turn = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    Q = P[::-1].copy()
    Q[:, :2] = (Q[:, :2] - centre) @ turn.T + centre
    points = np.concatenate([P, Q])
    first, sizes = np.array([0, 4], dtype=np.int64), np.array([4, 4], dtype=np.int64)
    pairs = np.array([[0, 1]], dtype=np.int64)
    for coincident in (0.0, 1e-3):
        point_pair, st, overlap_pair, _, status = _kernel.intersect_curve_pairs(points, first, sizes, pairs,
                                                                               1e-12, 20000, coincident)
        assert status[0] == 0
        assert len(overlap_pair) == 0
        np.testing.assert_allclose(st, [[0.5, 0.5]], atol=1e-12)


def _box_and_arc():
    """A 2 x 2 x 2 box at the origin and, behind it in the front view, the half circle of
    radius 3 in z = 0 on the far side (y >= 0) as two exact rational quadratics: hidden
    where |x| < 1, visible beyond."""
    import cadquery as cq

    import importers

    scene = importers.load(cq.Workplane().box(2, 2, 2).val())
    w = math.sqrt(0.5)
    quarter = lambda a, b: np.array([[*a, 0.0, 1.0], [w * (a[0] + b[0]), w * (a[1] + b[1]), 0.0, w],  # noqa: E731
                                     [*b, 0.0, 1.0]])
    arcs = [quarter((3.0, 0.0), (0.0, 3.0)), quarter((0.0, 3.0), (-3.0, 0.0))]
    return scene, View.named("front"), arcs


def test_hidden_on_segments_and_bisection_are_the_point_queries_in_sequence():
    """The kernel's visibility of segment points (one call for all) is hidden_at at the
    points _points3 evaluates, and its bisection of each change keeps exactly the brackets
    of the plain bisection asked point by point."""
    from illustrator import hlr

    scene, view, arcs = _box_and_arc()
    cands = Lines.of_nets(arcs, EDGE).projected(view)
    rows = hlr.SegmentRows.of(cands)
    diagonal = scene.diagonal()
    which = np.repeat([0, 1], 50)
    s = np.tile(np.linspace(0.0, 1.0, 50), 2)
    none = np.full(len(s), -1, dtype=np.int64)
    points = np.concatenate([cands.points_at(c, s[which == c]) for c in (0, 1)])
    expected = hlr.hidden_at(scene, view, points, none, diagonal, np.full((len(s), 2), -1))
    got = rows.hidden(scene, view, which, s, none, np.full((len(s), 2), -1), diagonal)
    assert np.array_equal(got, expected)
    assert 0 < np.count_nonzero(got) < len(got)  # both visible and hidden points were asked

    # One change per arc, where x = +-1: in the second half of the first arc (from x = 3
    # to 0; its middle is at 45 degrees, x = 2.12) and the first half of the second.
    lo, hi = np.array([0.5, 0.0]), np.array([1.0, 0.5])
    hidden_lo = np.array([False, True])
    one = np.full((2, 2), -1, dtype=np.int64)
    got_lo, got_hi = rows.bisect(scene, view, np.array([0, 1]), lo, hi, hidden_lo, np.array([-1, -1]), one,
                                 diagonal)
    for k in range(2):
        a, b = lo[k], hi[k]
        for _ in range(hlr.BISECTION_STEPS):
            m = 0.5 * (a + b)
            point = cands.points_at(k, np.array([m]))
            if hlr.hidden_at(scene, view, point, np.array([-1]), diagonal, one[:1])[0] == hidden_lo[k]:
                a = m
            else:
                b = m
        assert (got_lo[k], got_hi[k]) == (a, b)
        x = cands.points_at(k, np.array([0.5 * (a + b)]))[0, 0]
        assert abs(abs(x) - 1.0) < 1e-6  # the box's side, seen from the front


def test_segment_queries_reject_bad_rows():
    from illustrator import hlr

    scene, view, arcs = _box_and_arc()
    cands = Lines.of_nets(arcs, EDGE).projected(view)
    rows = hlr.SegmentRows.of(cands)
    with pytest.raises(ValueError, match="no such segment"):
        rows.hidden(scene, view, np.array([2]), np.array([0.5]), np.array([-1]), np.full((1, 2), -1), 1.0)
    with pytest.raises(ValueError, match="not in"):
        rows.bisect(scene, view, np.array([0]), np.array([0.0]), np.array([1.5]), np.array([False]),
                    np.array([-1]), np.full((1, 2), -1), 1.0)
    bad = hlr.SegmentRows(rows.nets * np.array([1.0, 1.0, 1.0, -1.0]), rows.first, rows.size)
    with pytest.raises(ValueError, match="non-positive weight"):
        bad.hidden(scene, view, np.array([0]), np.array([0.5]), np.array([-1]), np.full((1, 2), -1), 1.0)


@pytest.mark.requires_shared_data
def test_segment_points_in_one_batch_are_the_points_asked_alone(shared_data, monkeypatch):
    """Points asked in runs along their lines try the sub-patch that hid the previous
    point first (visibility.hpp, hint): the answers are those of each point asked on its
    own, with no hint. Asked of the silhouette samples classify takes (rays grazing their
    own faces; on 11752's front view some run along a tangle of tangent faces, where a
    hint accepting hits within the graze reach called one point hidden that the walk
    calls visible)."""
    import importers
    from illustrator import hlr
    from illustrator.drawing import draw

    asked = []
    plain = hlr.SegmentRows.hidden

    def keep(rows, scene, view, which, s, own, leaving, diagonal):
        asked.append((rows, which, s, own, leaving, diagonal))
        return plain(rows, scene, view, which, s, own, leaving, diagonal)

    monkeypatch.setattr(hlr.SegmentRows, "hidden", keep)
    scene = importers.load(shared_data / "step" / "11752.stp", intersections=True)
    lines = draw(scene, view="front").lines
    rows, which, s, own, leaving, diagonal = asked[0]
    pick = np.flatnonzero(own >= 0)
    which, s, own, leaving = which[pick], s[pick], own[pick], leaving[pick]
    batch = plain(rows, scene, lines.view, which, s, own, leaving, diagonal)
    alone = np.array([plain(rows, scene, lines.view, which[i:i + 1], s[i:i + 1], own[i:i + 1],
                            leaving[i:i + 1], diagonal)[0] for i in range(len(s))])
    assert 0 < np.count_nonzero(alone) < len(alone)
    assert np.array_equal(batch, alone)


NEAR_JOINTS = json.loads((Path(__file__).parent / "data" / "curve_pairs_near_joints.json").read_text())


@pytest.mark.parametrize("case", NEAR_JOINTS["cases"], ids=[c["name"] for c in NEAR_JOINTS["cases"]])
def test_crossings_left_out_beside_near_joints_lie_next_to_both_ends(case):
    """Where an end of one curve lies on the other within the coincident distance only,
    next to the other's own end, the kernel does not clip the near pieces there to
    rounding level (curve_intersect.hpp, step 3): an exact crossing it leaves out cuts
    only pieces shorter than a few coincident distances from both curves' ends (the
    joint's end point lies within 2 of them from the other's end, the near pieces beside
    it about one more). A crossing away from either curve's ends (an end lying on the
    other curve's middle: where a silhouette meets an edge, the edge's visibility can
    change) is found. Every crossing OCC's intersector finds is reported (to 1e-9 in
    parameter) or such a one; every point reported lies on both curves."""
    from illustrator.bench.occ_oracle import occ_intersect_curves
    from illustrator.path_pieces import evaluate

    coincident = NEAR_JOINTS["coincident"]
    P, Q = np.array(case["P"]), np.array(case["Q"])
    points = np.concatenate([P, Q])
    first, sizes = np.array([0, len(P)], dtype=np.int64), np.array([len(P), len(Q)], dtype=np.int64)
    _, st, _, _, status = _kernel.intersect_curve_pairs(points, first, sizes, np.array([[0, 1]], dtype=np.int64),
                                                        1e-12, 20000, coincident)
    assert status[0] == 0
    if len(st):
        gap = np.linalg.norm(evaluate(P, st[:, 0]) - evaluate(Q, st[:, 1]), axis=1)
        assert gap.max() <= 1e-9 * coincident
    occ = occ_intersect_curves(P, Q)
    ends = lambda c: evaluate(c, np.array([0.0, 1.0]))  # noqa: E731
    for s, t in zip(occ.s, occ.t):
        if len(st) and np.min(np.abs(st[:, 0] - s) + np.abs(st[:, 1] - t)) <= 1e-9:
            continue
        x = evaluate(P, np.array([s]))[0]
        from_p, from_q = (np.linalg.norm(ends(c) - x, axis=1).min() / coincident for c in (P, Q))
        assert max(from_p, from_q) <= 3.0, \
            f"crossing at s = {s}, t = {t} left out {from_p:.2f} and {from_q:.2f} coincident distances from the ends"


def _plain_splits(count, owners, values, merge):
    """sorted_splits by sorting everything: each candidate's 0 and 1 and its values,
    clamped, by (candidate, value); a value within `merge` of the one before dropped; the
    last of each candidate 1."""
    rows = sorted([(c, 0.0) for c in range(count)] + [(c, 1.0) for c in range(count)] +
                  [(int(c), min(max(float(v), 0.0), 1.0)) for c, v in zip(owners, values)])
    out = []
    for k, (c, v) in enumerate(rows):
        if k == 0 or c != rows[k - 1][0] or v - rows[k - 1][1] > merge:
            out.append([c, v])
        if k + 1 == len(rows) or rows[k + 1][0] != c:
            out[-1][1] = 1.0
    return np.array([v for _, v in out]), np.array([c for c, _ in out])


def test_sorted_splits_match_a_plain_sort():
    rng = np.random.default_rng(7)
    count = 50
    owners = rng.integers(0, count, 600)
    # Clusters of near-equal values (a crossing found from both of its curves), values
    # outside [0, 1] by rounding, and exact ends.
    values = rng.choice([0.0, 1.0, 0.25, 0.5, 0.5 + 4e-10, 0.5 + 8e-10, -1e-12, 1 + 1e-12, 0.75], 600)
    values = np.where(rng.random(600) < 0.5, rng.random(600), values)
    got_values, got_owners = _kernel.sorted_splits(count, owners, values, 1e-9)
    want_values, want_owners = _plain_splits(count, owners, values, 1e-9)
    assert np.array_equal(got_owners, want_owners)
    assert np.array_equal(got_values, want_values)
    with pytest.raises(ValueError, match="owner 1"):
        _kernel.sorted_splits(2, np.array([0, 2]), np.array([0.5, 0.5]), 1e-9)


def test_hidden_under_visible_follows_the_overlap_both_ways():
    """Line 0 on [0.2, 0.6] is line 1 on [0.9, 0.5] (reversed). Line 0's hidden piece
    [0.2, 0.4] has its middle's image at 0.8, inside line 1's visible [0.4, 1] (dropped);
    its hidden [0.6, 0.8] lies past the overlap, and so do line 1's hidden [0, 0.4] and
    line 2's hidden piece, which has no overlap (all kept)."""
    candidate = np.array([0, 0, 0, 1, 1, 2])
    s0 = np.array([0.2, 0.4, 0.6, 0.0, 0.4, 0.0])
    s1 = np.array([0.4, 0.6, 0.8, 0.4, 1.0, 1.0])
    visible = np.array([0, 1, 0, 0, 1, 0], dtype=np.uint8)
    overlaps = np.array([[0, 0.2, 0.6, 1, 0.9, 0.5]])
    drop = _kernel.hidden_under_visible(candidate, s0, s1, visible, overlaps, 1e-9)
    assert drop.tolist() == [1, 0, 0, 0, 0, 0]
    # From line 1's side: its hidden [0.6, 0.8] has its middle's image at 0.4, the end of
    # line 0's visible [0.2, 0.4] (dropped).
    candidate = np.array([1, 1, 0, 0])
    s0, s1 = np.array([0.6, 0.0, 0.2, 0.4]), np.array([0.8, 0.6, 0.4, 1.0])
    visible = np.array([0, 1, 1, 0], dtype=np.uint8)
    drop = _kernel.hidden_under_visible(candidate, s0, s1, visible, overlaps, 1e-9)
    assert drop.tolist() == [1, 0, 0, 0]
