"""The line cover's kernel (illustrator/line_cover.py, kernel/line_cover.hpp) against a
brute-force greedy pass: every sample measured against every segment with the numpy
point-to-segment distance, pieces taken run by run, kept pieces joining the lines after
their run. Random polylines and pieces, points exactly at the cover distance, zero-length
segments, no visible lines; and the flattening's chords against its own rule."""

from __future__ import annotations

import numpy as np
import pytest

from illustrator import _kernel, line_cover
from illustrator.line_cover import CurveRows, covered_pieces
from illustrator.path_pieces import evaluate


def segment_distances(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (k, m) of each point q (k, 2) to each segment a-b (m, 2)."""
    ab = b - a
    ab2 = np.maximum(np.einsum("mj,mj->m", ab, ab), np.finfo(float).tiny)
    f = np.clip(np.einsum("kmj,mj->km", q[:, None, :] - a[None], ab) / ab2, 0.0, 1.0)
    gap = a[None] + f[..., None] * ab[None] - q[:, None, :]
    return np.sqrt(np.einsum("kmj,kmj->km", gap, gap))


def segments_of(points: np.ndarray, offsets) -> tuple[np.ndarray, np.ndarray]:
    a = [points[i:j - 1] for i, j in zip(offsets[:-1], offsets[1:]) if j - i >= 2]
    b = [points[i + 1:j] for i, j in zip(offsets[:-1], offsets[1:]) if j - i >= 2]
    return (np.concatenate(a), np.concatenate(b)) if a else (np.zeros((0, 2)), np.zeros((0, 2)))


def brute_force(lines, line_offsets, samples, piece_lines, piece_offsets, run_first, cover):
    a, b = segments_of(lines, line_offsets)
    covered = np.zeros(len(samples), dtype=bool)
    for r0, r1 in zip(run_first[:-1], run_first[1:]):
        for i in range(r0, r1):
            covered[i] = len(a) > 0 and bool(np.all(segment_distances(samples[i], a, b).min(axis=1) <= cover))
        for i in range(r0, r1):
            if not covered[i]:
                pa, pb = segments_of(piece_lines[piece_offsets[i]:piece_offsets[i + 1]],
                                     [0, piece_offsets[i + 1] - piece_offsets[i]])
                a, b = np.concatenate([a, pa]), np.concatenate([b, pb])
    return covered


def polylines(rng, count, scale):
    """Random polylines: short wiggly ones (arcs followed closely), and long straight
    segments across the field, some along an axis; some points repeated (zero-length
    segments)."""
    out = []
    for _ in range(count):
        kind = rng.integers(3)
        if kind == 0:
            start = rng.uniform(0, 10, 2)
            steps = rng.normal(0, scale, (rng.integers(2, 18), 2))
            p = start + np.cumsum(steps, axis=0)
        elif kind == 1:
            p = rng.uniform(0, 10, (2, 2))
            if rng.random() < 0.3:
                p[1, 1] = p[0, 1]
        else:
            p = rng.uniform(0, 10, (rng.integers(2, 6), 2))
        if rng.random() < 0.2:
            k = rng.integers(len(p))
            p = np.insert(p, k, p[k], axis=0)
        out.append(p)
    offsets = np.concatenate([[0], np.cumsum([len(p) for p in out])]).astype(np.int64)
    return np.concatenate(out), offsets


def samples_near(rng, points, count, spread):
    """Sample points (count, 9, 2) scattered around the points: near lines, on them, off."""
    centres = points[rng.integers(len(points), size=count)]
    return centres[:, None, :] + rng.normal(0, spread, (count, 9, 2)) * rng.random((count, 1, 1))


@pytest.mark.parametrize("seed", range(6))
def test_cover_matches_brute_force_on_random_lines(seed):
    rng = np.random.default_rng(seed)
    cover = 0.05
    lines, line_offsets = polylines(rng, 40, 0.1)
    piece_lines, piece_offsets = polylines(rng, 120, 0.05)
    # Samples along the visible lines and along the pieces themselves, so that pieces
    # cover one another as well as being covered by the visible lines.
    samples = np.concatenate([samples_near(rng, lines, 60, 0.06), samples_near(rng, piece_lines, 60, 0.06)])
    samples = samples[rng.permutation(len(samples))]
    cuts = np.sort(rng.choice(np.arange(1, len(samples)), size=30, replace=False))
    run_first = np.concatenate([[0], cuts, [len(samples)]]).astype(np.int64)
    got = covered_pieces(lines, line_offsets, samples, piece_lines, piece_offsets, run_first, cover)
    expected = brute_force(lines, line_offsets, samples, piece_lines, piece_offsets, run_first, cover)
    assert 0 < np.count_nonzero(expected) < len(expected)  # the case tests both answers
    np.testing.assert_array_equal(got, expected)


def one_piece_at(points):
    return np.array([np.resize(np.asarray(points, dtype=float), (9, 2))])


# A cover distance and offsets whose squares are exact in binary (3-4-5 in eighths).
EXACT_COVER = 0.625


@pytest.mark.parametrize("point, inside", [
    ((2.0, 0.625), True),  # straight across the middle of the segment, at the distance
    ((2.0, np.nextafter(0.625, 1.0)), False),
    ((4.625, 0.0), True),  # beyond its end, along it
    ((np.nextafter(4.625, 5.0), 0.0), False),
    ((-0.625, 0.0), True),
    ((4.375, 0.5), True),  # off the end, at 0.625 from it
    ((4.375, np.nextafter(0.5, 1.0)), False),
])
def test_points_exactly_at_the_cover_distance_are_covered(point, inside):
    lines, offsets = np.array([[0.0, 0.0], [4.0, 0.0]]), np.array([0, 2])
    samples = one_piece_at([point])
    args = (lines, offsets, samples, np.zeros((1, 2)), np.array([0, 1]), np.array([0, 1]), EXACT_COVER)
    assert bool(covered_pieces(*args)[0]) == bool(brute_force(*args)[0]) == inside


def test_zero_length_segments_cover_as_points():
    # A polyline that stays at one point, and one with a repeated point in its middle.
    lines = np.array([[1.0, 1.0], [1.0, 1.0], [5.0, 5.0], [6.0, 5.0], [6.0, 5.0], [6.0, 6.0]])
    offsets = np.array([0, 2, 6])
    cover = 0.25
    samples = np.concatenate([one_piece_at([(1.0, 1.25)]), one_piece_at([(1.0, np.nextafter(1.25, 2.0))]),
                              one_piece_at([(6.25, 5.0), (6.0, 5.25), (5.5, 4.75)]),
                              one_piece_at([(6.3, 4.8)])])
    run_first = np.arange(len(samples) + 1)
    piece_lines, piece_offsets = np.zeros((len(samples), 2)) + 100.0, np.arange(len(samples) + 1)
    got = covered_pieces(lines, offsets, samples, piece_lines, piece_offsets, run_first, cover)
    expected = brute_force(lines, offsets, samples, piece_lines, piece_offsets, run_first, cover)
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(got, [True, False, True, False])


def test_without_visible_lines_hidden_pieces_cover_later_runs_only():
    """Pieces A (run 0) and B (run 0, on A) both stay: a run is tested against the lines
    kept before it. C (run 1, on A) is covered by A; D (run 1, on C) stays, since C was
    dropped; E (run 2, on D) is covered by D."""
    line = lambda y, x0=0.0, x1=10.0: np.array([[x0, y], [x1, y]])  # noqa: E731
    along = lambda y, x0=0.0, x1=10.0: np.stack(  # noqa: E731
        [np.linspace(x0, x1, 11)[1:-1], np.full(9, y)], axis=1)[None]
    pieces = [line(0.0), line(0.01, 2, 8), line(0.0, 1, 9), line(3.0), line(3.0, 4, 6)]
    samples = np.concatenate([along(0.0), along(0.01, 2, 8), along(0.0, 1, 9), along(3.0), along(3.0, 4, 6)])
    piece_lines = np.concatenate(pieces)
    piece_offsets = np.arange(0, 2 * len(pieces) + 1, 2)
    run_first = np.array([0, 2, 4, 5])
    empty, empty_offsets = np.zeros((0, 2)), np.array([0])
    got = covered_pieces(empty, empty_offsets, samples, piece_lines, piece_offsets, run_first, 0.05)
    expected = brute_force(empty, empty_offsets, samples, piece_lines, piece_offsets, run_first, 0.05)
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(got, [False, False, True, False, True])


def test_cover_rejects_bad_input():
    lines, offsets = np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([0, 2])
    samples = one_piece_at([(0.5, 0.0)])
    good = (np.zeros((1, 2)), np.array([0, 1]), np.array([0, 1]))
    with pytest.raises(ValueError, match="not finite"):
        covered_pieces(lines, offsets, samples * np.nan, *good, 0.1)
    with pytest.raises(ValueError, match="offsets"):
        covered_pieces(lines, np.array([0, 3]), samples, *good, 0.1)
    with pytest.raises(ValueError, match="run offsets"):
        covered_pieces(lines, offsets, samples, good[0], good[1], np.array([0, 2]), 0.1)
    with pytest.raises(ValueError, match="positive"):
        covered_pieces(lines, offsets, samples, *good, 0.0)


class Curve:
    def __init__(self, points2):
        self.points2 = points2


def test_flattened_chords_follow_the_rule():
    """Each polyline has FLATTEN_START * 2^k chords, uniform in the piece's parameter,
    the fewest for which every chord's middle lies within the chord error (up to
    FLATTEN_MAX); a straight segment is one chord, and so is a piece whose control
    points lie within the chord error of its chord (then all of it does, checked
    densely here)."""
    rng = np.random.default_rng(3)
    curves = [Curve(np.column_stack([rng.uniform(-5, 5, (k, 2)) * w[:, None], w]))
              for k in (2, 3, 4, 6) for w in [rng.uniform(0.5, 2.0, k)]]
    size = np.array([len(c.points2) for c in curves])
    rows = CurveRows(np.concatenate([c.points2 for c in curves]), np.concatenate([[0], np.cumsum(size)[:-1]]),
                     size)
    curve = np.array([0, 1, 1, 2, 3, 3])
    s0 = np.array([0.0, 0.0, 0.3, 0.1, 0.0, 0.9])
    s1 = np.array([1.0, 1.0, 0.31, 0.7, 1.0, 1.0])
    chord_error = 1e-3
    xy, offsets = rows.flatten(curve, s0, s1, chord_error)

    def worst(i, n):
        s = s0[i] + (s1[i] - s0[i]) * np.linspace(0, 1, n + 1)
        p = evaluate(curves[curve[i]].points2, s)
        m = evaluate(curves[curve[i]].points2, 0.5 * (s[:-1] + s[1:]))
        return segment_distances(m, p[:-1], p[1:]).diagonal().max(), p

    flat_pieces = 0
    for i in range(len(curve)):
        chords = offsets[i + 1] - offsets[i] - 1
        if len(curves[curve[i]].points2) == 2:
            assert chords == 1
            continue
        net = _kernel.restrict_batch(curves[curve[i]].points2[None], s0[i:i + 1], s1[i:i + 1])[0]
        control = net[:, :2] / net[:, 2:]
        if segment_distances(control[1:-1], control[:1], control[-1:]).max() <= chord_error:
            flat_pieces += 1
            assert chords == 1
            dense = evaluate(curves[curve[i]].points2, np.linspace(s0[i], s1[i], 257))
            ends = xy[offsets[i]:offsets[i + 1]]
            assert segment_distances(dense, ends[:1], ends[1:]).max() <= chord_error
            continue
        assert chords >= line_cover.FLATTEN_START and chords <= line_cover.FLATTEN_MAX
        error, p = worst(i, chords)
        np.testing.assert_allclose(xy[offsets[i]:offsets[i + 1]], p, rtol=0, atol=1e-12)
        assert error <= chord_error or chords == line_cover.FLATTEN_MAX
        if chords > line_cover.FLATTEN_START:
            assert worst(i, chords // 2)[0] > chord_error
    assert flat_pieces == 1, "the short piece (s in [0.3, 0.31]) is the one flat piece of the set"
