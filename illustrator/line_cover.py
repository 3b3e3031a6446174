"""Hidden pieces lying under visible lines in the drawing (DESIGN.md, "Hidden lines": a
hidden line under a visible one is not drawn twice).

The overlaps the curve intersector reports (hlr.drop_hidden_under_visible) catch one
line met by another along a stretch, but not every pair of lines that coincide in the
drawing: an edge and its mirror image behind it (the rounded end of a keyway seen from
the side: both halves of one closed edge project onto one curve, and the pair reaches
its clipping cap), a cylinder's silhouette and the tangent edge it runs along, one
line found from two patches. Here a hidden piece is dropped when points along it all
lie within COVER of the visible lines, measured on polylines that follow the visible
pieces within a fraction of that distance. The same holds among hidden pieces: one of
two coinciding hidden lines is drawn (an edge and a silhouette along it, a contour
found from two patches).

Python decides what is measured (the runs, their order, the samples, the chord error);
the kernel flattens the lines and runs the greedy pass over a grid of their segments
(kernel/flatten.hpp, segment_grid.hpp, line_cover.hpp).
"""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np

from . import _kernel

# A hidden piece whose samples all lie this close (in drawing tolerances) to visible
# lines is under them: the tolerance bounds the drawn curves' own error, and lines
# that coincide in the model do so within its tolerance (1e-7 to 1e-6 of the size),
# far below the default drawing tolerance of 1e-5 of the size.
COVER = 4.0

# Points tested along each hidden piece (its ends excluded: they are where it meets
# other lines).
COVER_SAMPLES = 9

# Visible pieces are followed by polylines whose chords stay within this fraction of
# the cover distance at their middles, starting from FLATTEN_START chords and doubling
# up to FLATTEN_MAX.
FLATTEN = 0.25
FLATTEN_START = 16
FLATTEN_MAX = 4096


@dataclass(frozen=True)
class CurveRows:
    """The candidates' projected control points stacked for the kernel: curve c is rows
    first[c] .. first[c] + size[c] of points (w x, w y, w)."""

    points: np.ndarray
    first: np.ndarray
    size: np.ndarray

    @staticmethod
    def of(cands) -> CurveRows:
        """The rows of Candidates, shared."""
        return CurveRows(np.ascontiguousarray(cands.points2, dtype=np.float64), cands.first, cands.size)

    def flatten(self, curve, s0, s1, chord_error: float) -> tuple[np.ndarray, np.ndarray]:
        """Polylines along curve[i] on [s0[i], s1[i]], each chord's middle within
        chord_error of the curve: points (N, 2) and offsets (n + 1)."""
        return _kernel.flatten_curves(self.points, self.first, self.size, _index(curve), _values(s0),
                                      _values(s1), chord_error, FLATTEN_START, FLATTEN_MAX)

    def at(self, curve, s) -> np.ndarray:
        """Points (n, k, 2) of curve[i] at the parameters s[i, :]."""
        return _kernel.curve_points(self.points, self.first, self.size, _index(curve),
                                    np.ascontiguousarray(s, dtype=np.float64))


def _index(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.int64)


def _values(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def covered_pieces(lines, line_offsets, samples, piece_lines, piece_offsets, run_first,
                   cover: float) -> np.ndarray:
    """Which hidden pieces are covered (bool per piece, in processing order): all their
    samples (pieces, k, 2) within `cover` of the lines (points + offsets) or of the
    polylines (points + offsets, one per piece) of the pieces kept in earlier runs
    (run r is pieces run_first[r] .. run_first[r + 1] - 1)."""
    return _kernel.cover_pieces(_values(lines).reshape(-1, 2), _index(line_offsets),
                                _values(samples).reshape(len(samples), -1, 2),
                                _values(piece_lines).reshape(-1, 2), _index(piece_offsets),
                                _index(run_first), float(cover)).astype(bool)


def _runs(candidate: np.ndarray, s0: np.ndarray, s1: np.ndarray, members: np.ndarray):
    """The members (piece indices) ordered by candidate and start, and the offsets of
    their runs: consecutive pieces of one candidate, touching, in order along it."""
    order = members[np.lexsort((s0[members], candidate[members]))]
    c, a, b = candidate[order], s0[order], s1[order]
    new = np.concatenate([[True], (c[1:] != c[:-1]) | (a[1:] > b[:-1])])
    return order, np.append(np.flatnonzero(new), len(order))


def drop_hidden_covered(cands, pieces, tolerance: float):
    """The pieces without the hidden ones lying under visible lines or under a longer
    hidden line kept (within COVER drawing tolerances at COVER_SAMPLES points along
    them): one line drawn hidden twice shows its dashes out of step, as a solid line.

    The hidden pieces are taken run by run (consecutive pieces of one candidate), all
    pieces of a run tested against the lines kept before it, longest run first."""
    visible = pieces.visible
    if np.all(visible):
        return pieces
    candidate, s0, s1 = pieces.candidate, pieces.s0, pieces.s1
    cover = COVER * tolerance
    chord_error = FLATTEN * cover
    rows = CurveRows.of(cands)
    order, first = _runs(candidate, s0, s1, np.flatnonzero(visible))
    lines, line_offsets = rows.flatten(candidate[order[first[:-1]]], s0[order[first[:-1]]],
                                       s1[order[first[1:] - 1]], chord_error)

    order, first = _runs(candidate, s0, s1, np.flatnonzero(~visible))
    fractions = np.linspace(0.0, 1.0, COVER_SAMPLES + 2)[1:-1]
    q = rows.at(candidate[order], s0[order, None] + (s1 - s0)[order, None] * fractions)
    # A run's length: along its samples, piece after piece (not across to the next run).
    steps = np.linalg.norm(np.diff(q.reshape(-1, 2), axis=0), axis=1)
    steps[first[1:-1] * COVER_SAMPLES - 1] = 0.0
    length = np.add.reduceat(np.append(steps, 0.0), first[:-1] * COVER_SAMPLES)
    by_length = np.argsort(-length, kind="stable")
    count = np.diff(first)[by_length]
    run_first = np.concatenate([[0], np.cumsum(count)])
    taken = np.repeat(first[:-1][by_length] - run_first[:-1], count) + np.arange(run_first[-1])
    hidden = order[taken]
    piece_lines, piece_offsets = rows.flatten(candidate[hidden], s0[hidden], s1[hidden], chord_error)
    covered = covered_pieces(lines, line_offsets, q[taken], piece_lines, piece_offsets, run_first, cover)
    keep = np.ones(len(pieces), dtype=bool)
    keep[hidden[covered]] = False
    return pieces.take(keep)
