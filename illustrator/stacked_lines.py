"""Candidates that are one curve in the drawing: edges stacked along the view direction.

In a front, top or side view of a prismatic part most edges have twins behind them (the
top and bottom edges of an extruded profile seen from above) whose projections have the
same control points up to rounding. Each such group is intersected with the other lines
once, through one member: k stacked copies of a curve that crosses k stacked copies of
another made k^2 pairs of the same curves (a side view of NIST FTC 10: 73,653 pairs,
8,382 with stacks taken once; a front view of a KiCad LQFP: 34,503 and 1,655). Every
member is split where its group's representative is, and the members overlap one
another end to end.

Curves group when their projected control points agree to STACK_QUANTUM of the drawing
tolerance and their weights (relative to the first) to WEIGHT_QUANTUM, in either
direction: a reversed curve is the same curve with s -> 1 - s. Points that straddle a
rounding boundary stay apart and are intersected as before. Silhouettes are not
grouped: with them grouped too, a visible silhouette piece 5 drawing tolerances long
went missing in a top view of NIST FTC 10 (why was not traced).

Where one of two nearly coincident curves (a B-spline circle and the exact circle beside
it, 3 drawing tolerances apart) meets a stack, the intersector now pairs it with the
representative instead of with each member, in the other order where the member's
index was the smaller; near coincidence its answer depends on the order, and which of
two hidden lines that close is drawn can change (AS1 and DM1 top views, 15 and 27
tolerances apart). Visible lines were the same within the tolerance on 32 views.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .lines import SILHOUETTE, Candidates

# Control points (in the drawing) closer than this fraction of the drawing tolerance
# are one point: far below what a drawing shows, far above the rounding of two
# projections of stacked edges (1e-16 of the model's size).
STACK_QUANTUM = 1e-4
WEIGHT_QUANTUM = 1e-9
# Keys are int64: coordinates beyond this many quanta (a tolerance asked far finer than
# double precision resolves on the model) are not grouped.
MAX_KEY = 2.0 ** 62


@dataclass(frozen=True)
class StackedGroups:
    """Candidate c is the drawing curve of representative `reps[group[c]]`, with its
    parameter reversed against it where `flipped[c]`."""

    reps: np.ndarray     # (g,) candidate indices, ascending
    group: np.ndarray    # (n,) index into reps
    flipped: np.ndarray  # (n,) bool

    @property
    def trivial(self) -> bool:
        return len(self.reps) == len(self.group)

    @property
    def against(self) -> np.ndarray:
        """(n,) bool: the member runs against its representative, reading its s as 1 - s."""
        return self.flipped != self.flipped[self.reps[self.group]]

    def members(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(members ordered by group, each group's first position in it, its size)."""
        order = np.argsort(self.group, kind="stable")
        counts = np.bincount(self.group, minlength=len(self.reps))
        return order, np.cumsum(counts) - counts, counts

    def splits(self, owners: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Split parameters of the representatives (owners index reps) as every member's
        (owners index the candidates), unsorted."""
        counts = np.bincount(owners, minlength=len(self.reps))
        starts = np.cumsum(counts) - counts
        per = counts[self.group]
        owner = np.repeat(np.arange(len(self.group)), per)
        v = values[np.argsort(owners, kind="stable")][np.repeat(starts[self.group], per) + _ranks(per)]
        return owner, _read(self.against[owner], v)

    def overlaps(self, rows: np.ndarray) -> np.ndarray:
        """Overlap rows (line, a0, a1, other, b0, b1) between representatives (lines
        index reps) as rows between all their members, with each group's members
        overlapping one another end to end."""
        order, first, counts = self.members()
        out = [self._cross(rows, order, first, counts)] if len(rows) else []
        for size in np.unique(counts[counts > 1]):
            groups = np.flatnonzero(counts == size)
            i, j = np.triu_indices(int(size), 1)
            a = order[first[groups][:, None] + i].ravel()
            b = order[first[groups][:, None] + j].ravel()
            # Canonical parameter 0 is a0 on a and b0 on b: the map runs end to end.
            out.append(np.column_stack([a, self._end(a, 0.0), self._end(a, 1.0),
                                        b, self._end(b, 0.0), self._end(b, 1.0)]))
        return np.concatenate(out) if out else np.zeros((0, 6))

    def _end(self, line: np.ndarray, s: float) -> np.ndarray:
        return _read(self.flipped[line], np.full(len(line), s))

    def _cross(self, rows, order, first, counts) -> np.ndarray:
        gi, gj = rows[:, 0].astype(np.int64), rows[:, 3].astype(np.int64)
        nj = counts[gj]
        per = counts[gi] * nj
        row = np.repeat(np.arange(len(rows)), per)
        q = _ranks(per)
        a = order[first[gi][row] + q // nj[row]]
        b = order[first[gj][row] + q % nj[row]]
        r = rows[row]
        fa, fb = self.against[a][:, None], self.against[b][:, None]
        return np.column_stack([a, _read(fa, r[:, 1:3]), b, _read(fb, r[:, 4:6])])


def stacked_groups(cands: Candidates, tolerance: float, boxes: np.ndarray | None = None) -> StackedGroups:
    """Group the candidates whose drawings are one curve (see the module's docstring).
    `boxes`, the candidates' boxes in the drawing (n, 4) if known, spare the grouping
    where no two are the same (a third of a small drawing's time went to it)."""
    n = len(cands)
    group = np.arange(n)
    flipped = np.zeros(n, dtype=bool)
    trivial = StackedGroups(np.arange(n), group, flipped)
    if n < 2:
        return trivial
    quantum = STACK_QUANTUM * tolerance
    h = cands.points2
    if not np.abs(h[:, :2] / h[:, 2:]).max() < MAX_KEY * quantum:
        return trivial  # a tolerance too fine to key by
    if boxes is not None:
        # One curve has one box; boxes that differ after rounding (or straddle a rounding
        # boundary) leave their curves apart.
        key = np.rint(np.asarray(boxes, dtype=np.float64) / quantum).astype(np.int64)
        if len(np.unique(_rows_as_bytes(key))) == n:
            return trivial
    # All candidates keyed at once: nets padded to the largest size by repeating their
    # last point, with the size in the key, so that one np.unique groups them.
    size = cands.size
    steps = np.arange(size.max())
    last = (cands.first + size - 1)[:, None]
    forward = _key(h[np.minimum(cands.first[:, None] + steps, last)], size, quantum)
    backward = _key(h[np.maximum(last - steps, cands.first[:, None])], size, quantum)
    # Padding repeats the reversed net's last point (the first control point) too, so
    # the two keys of a curve compare like its two directions.
    diff = forward != backward
    first_diff = np.argmax(diff, axis=1)
    picked = np.take_along_axis(backward < forward, first_diff[:, None], axis=1)[:, 0] & diff.any(axis=1)
    picked &= cands.kind != SILHOUETTE
    key = np.where(picked[:, None], backward, forward)
    # Silhouettes keep keys of their own (their index), so that none groups.
    key[cands.kind == SILHOUETTE, 0] = -1 - np.flatnonzero(cands.kind == SILHOUETTE)
    _, first_of, inverse = np.unique(_rows_as_bytes(key), return_index=True, return_inverse=True)
    reps, group = np.unique(first_of[inverse.ravel()], return_inverse=True)
    return StackedGroups(reps, group.ravel(), picked)


def _read(against: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Parameters s of a representative as a member reads them (1 - s where it runs
    against it)."""
    return np.where(against, 1.0 - s, s)


def _ranks(per: np.ndarray) -> np.ndarray:
    """0, 1, .., per[k] - 1 for each k in turn: positions within runs laid end to end."""
    return np.arange(per.sum()) - np.repeat(np.cumsum(per) - per, per)


def _key(h: np.ndarray, size: np.ndarray, quantum: float) -> np.ndarray:
    """Integer rows naming the curves of homogeneous control points h (k, K, 3), padded
    nets of `size` points: the size, then the points, then the weights relative to the
    first."""
    w = h[..., 2]
    xy = h[..., :2] / w[..., None]
    relative = w / w[:, :1]
    return np.concatenate([size[:, None], np.rint(xy / quantum).reshape(len(h), -1),
                           np.rint(relative / WEIGHT_QUANTUM)], axis=1).astype(np.int64)


def _rows_as_bytes(rows: np.ndarray) -> np.ndarray:
    """Each row of a contiguous integer array as one opaque value, for np.unique."""
    rows = np.ascontiguousarray(rows)
    return rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).ravel()
