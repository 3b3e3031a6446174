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
"""

from __future__ import annotations

import numpy as np

from .path_pieces import evaluate, restrict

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


def flatten(points: np.ndarray, chord_error: float) -> np.ndarray:
    """Points (n, 2) along the planar rational piece (k, 3), the middle of every chord
    within chord_error of the curve's middle over that chord."""
    if len(points) == 2:  # a straight segment
        return evaluate(points, [0.0, 1.0])
    n = FLATTEN_START
    while True:
        s = np.linspace(0.0, 1.0, n + 1)
        p = evaluate(points, s)
        middles = evaluate(points, 0.5 * (s[:-1] + s[1:]))
        if n >= FLATTEN_MAX or np.max(segment_distance(middles, p[:-1], p[1:])) <= chord_error:
            return p
        n *= 2


def segment_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point q[i] to its segment a[i]-b[i]."""
    ab = b - a
    f = np.einsum("ij,ij->i", q - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), np.finfo(float).tiny)
    return np.linalg.norm(a + np.clip(f, 0.0, 1.0)[:, None] * ab - q, axis=1)


# Query points per block in nearest_distance: bounds its (points x segments) arrays;
# consecutive points along a line make a small box, which few segments meet.
DISTANCE_BLOCK = 32


def nearest_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray, reach: float = np.inf) -> np.ndarray:
    """Distance of each point q (k, 2) to the nearest of the segments a-b (m, 2); inf
    where that is farther than `reach` (segments farther from a block's box are not
    measured)."""
    lo_ab, hi_ab = np.minimum(a, b), np.maximum(a, b)
    out = np.full(len(q), np.inf)
    for k in range(0, len(q), DISTANCE_BLOCK):
        block = q[k:k + DISTANCE_BLOCK]
        meet = np.all(lo_ab <= block.max(axis=0) + reach, axis=1) & np.all(hi_ab >= block.min(axis=0) - reach, axis=1)
        if not np.any(meet):
            continue
        sa, sab = a[meet], b[meet] - a[meet]
        ab2 = np.maximum(np.einsum("mj,mj->m", sab, sab), np.finfo(float).tiny)
        f = np.clip(np.einsum("kmj,mj->km", block[:, None, :] - sa[None], sab) / ab2, 0.0, 1.0)
        gap = sa[None] + f[..., None] * sab[None] - block[:, None, :]
        out[k:k + DISTANCE_BLOCK] = np.sqrt(np.min(np.einsum("kmj,kmj->km", gap, gap), axis=1))
    return out


def _runs(pieces, visible: bool) -> list[list]:
    """Consecutive pieces of one candidate and visibility, in order along it."""
    out = []
    for p in sorted((p for p in pieces if p.visible == visible), key=lambda p: (p.candidate, p.s0)):
        if out and out[-1][-1].candidate == p.candidate and p.s0 <= out[-1][-1].s1:
            out[-1].append(p)
        else:
            out.append([p])
    return out


class Lines:
    """Polylines that hidden pieces are tested against, growing as pieces are kept, each
    with its box: the ones near a box found by one vectorised test."""

    def __init__(self, capacity: int):
        self.polylines: list[np.ndarray] = []
        self.boxes = np.empty((capacity, 4))

    def add(self, polyline: np.ndarray) -> None:
        self.boxes[len(self.polylines)] = np.concatenate([polyline.min(axis=0), polyline.max(axis=0)])
        self.polylines.append(polyline)

    def distance(self, q: np.ndarray, margin: float) -> np.ndarray:
        """Distance of each point q to the lines whose boxes meet the points' box grown
        by margin (inf if there are none)."""
        box = self.boxes[:len(self.polylines)]
        lo, hi = q.min(axis=0) - margin, q.max(axis=0) + margin
        near = np.flatnonzero(np.all(box[:, :2] <= hi, axis=1) & np.all(box[:, 2:] >= lo, axis=1))
        if len(near) == 0:
            return np.full(len(q), np.inf)
        a = np.concatenate([self.polylines[i][:-1] for i in near])
        b = np.concatenate([self.polylines[i][1:] for i in near])
        return nearest_distance(q, a, b, margin)


def drop_hidden_covered(cands, pieces, tolerance: float):
    """The pieces without the hidden ones lying under visible lines or under a longer
    hidden line kept (within COVER drawing tolerances at COVER_SAMPLES points along
    them): one line drawn hidden twice shows its dashes out of step, as a solid line.

    The hidden pieces are taken run by run (consecutive pieces of one candidate), all
    samples of a run in one batch, longest run first."""
    hidden = [p for p in pieces if not p.visible]
    if not hidden:
        return pieces
    cover = COVER * tolerance
    chord_error = FLATTEN * cover
    visible = _runs(pieces, True)
    lines = Lines(len(visible) + len(hidden))
    for run in visible:
        lines.add(flatten(restrict(cands[run[0].candidate].points2, run[0].s0, run[-1].s1), chord_error))
    fractions = np.linspace(0.0, 1.0, COVER_SAMPLES + 2)[1:-1]
    runs = []  # pieces of a run, their samples (pieces x COVER_SAMPLES, 2), its length
    for members in _runs(pieces, False):
        c = members[0].candidate
        s = np.concatenate([p.s0 + (p.s1 - p.s0) * fractions for p in members])
        q = evaluate(cands[c].points2, s).reshape(len(members), COVER_SAMPLES, 2)
        runs.append((members, q, float(np.sum(np.linalg.norm(np.diff(q.reshape(-1, 2), axis=0), axis=1)))))
    runs.sort(key=lambda run: -run[2])
    dropped = set()
    for members, q, _ in runs:
        # The middle samples first: most pieces are not under other lines, and one
        # sample shows it.
        covered = lines.distance(q[:, COVER_SAMPLES // 2], cover) <= cover
        if np.any(covered):
            rest = lines.distance(q[covered].reshape(-1, 2), cover) <= cover
            covered[covered] = np.all(rest.reshape(-1, COVER_SAMPLES), axis=1)
        dropped.update(id(p) for p, c in zip(members, covered) if c)
        for p, c in zip(members, covered):
            if not c:  # kept: later (shorter) hidden lines under it are dropped
                lines.add(flatten(restrict(cands[p.candidate].points2, p.s0, p.s1), chord_error))
    return [p for p in pieces if id(p) not in dropped]
