"""How far apart two line drawings are: both sampled densely as polylines, each sample's
distance to the nearest segment of the other drawing, in both directions.

The nearest segment is looked for among the two segments at the nearest vertex of the
other drawing (a KD-tree over its densified vertices): with vertices at most `spacing`
apart the answer is within spacing / 2 of the true distance, and exact whenever the
nearest segment ends at that vertex (nearly always).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from illustrator.hlr import Chain
from illustrator.path_pieces import evaluate

# Parameter samples per rational segment at least, before densifying the polyline: enough
# that the chords of a projected conic or cubic stay far below the sample spacing.
MIN_SAMPLES_PER_SEGMENT = 33

# The share of samples the "p99" figure leaves out.
PERCENTILE = 99.0


def chain_polylines(chains: list[Chain], spacing: float) -> list[np.ndarray]:
    """Each chain as one polyline (n, 2) in drawing coordinates, its rational pieces
    evaluated at about `spacing` along the curve."""
    out = []
    for chain in chains:
        parts = []
        for seg in chain.segments:
            coarse = evaluate(seg, np.linspace(0.0, 1.0, MIN_SAMPLES_PER_SEGMENT))
            length = float(np.sum(np.linalg.norm(np.diff(coarse, axis=0), axis=1)))
            count = max(MIN_SAMPLES_PER_SEGMENT, math.ceil(length / spacing) + 1)
            points = coarse if count == MIN_SAMPLES_PER_SEGMENT else \
                evaluate(seg, np.linspace(0.0, 1.0, count))
            parts.append(points if not parts else points[1:])
        if parts:
            out.append(np.concatenate(parts))
    return out


def densify(polyline: np.ndarray, spacing: float) -> np.ndarray:
    """The polyline with points inserted so that consecutive ones are at most `spacing` apart."""
    if len(polyline) < 2:
        return polyline
    steps = np.maximum(1, np.ceil(np.linalg.norm(np.diff(polyline, axis=0), axis=1) / spacing)).astype(int)
    starts = np.repeat(polyline[:-1], steps, axis=0)
    ends = np.repeat(polyline[1:], steps, axis=0)
    fractions = np.concatenate([np.arange(n) / n for n in steps])[:, None]
    return np.concatenate([starts + fractions * (ends - starts), polyline[-1:]])


def total_length(polylines: list[np.ndarray]) -> float:
    return float(sum(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)) for p in polylines if len(p) > 1))


@dataclass
class Polylines:
    """Densified polylines flattened: vertices, and whether vertex i starts a segment to i+1."""

    vertices: np.ndarray  # (n, 2)
    has_next: np.ndarray  # (n,) bool

    @staticmethod
    def of(polylines: list[np.ndarray], spacing: float) -> "Polylines":
        dense = [densify(p, spacing) for p in polylines if len(p)]
        if not dense:
            return Polylines(np.zeros((0, 2)), np.zeros(0, dtype=bool))
        has_next = [np.r_[np.ones(len(p) - 1, dtype=bool), False] for p in dense]
        return Polylines(np.concatenate(dense), np.concatenate(has_next))

    @staticmethod
    def join(*sets: "Polylines") -> "Polylines":
        return Polylines(np.concatenate([s.vertices for s in sets]),
                         np.concatenate([s.has_next for s in sets]))


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    denominator = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / denominator, 0.0, 1.0)
    return np.hypot(*(p - a - t[:, None] * ab).T)


def distances_to(points: np.ndarray, target: Polylines) -> np.ndarray:
    """Distance of each point (n, 2) to the segments (or lone vertex) at its nearest
    vertex of target; inf when target is empty."""
    if len(points) == 0:
        return np.zeros(0)
    if len(target.vertices) == 0:
        return np.full(len(points), np.inf)
    from scipy.spatial import cKDTree  # scipy comes with CadQuery, which this bench needs

    best, index = cKDTree(target.vertices).query(points, workers=-1)
    v = target.vertices
    for a, b, ok in ((index, np.minimum(index + 1, len(v) - 1), target.has_next[index]),
                     (np.maximum(index - 1, 0), index, (index > 0) & target.has_next[np.maximum(index - 1, 0)])):
        rows = np.flatnonzero(ok)
        best[rows] = np.minimum(best[rows], _segment_distance(points[rows], v[a[rows]], v[b[rows]]))
    return best


@dataclass
class Agreement:
    """Symmetric distance between two line sets, relative to the drawing's diagonal."""

    max: float  # the largest distance of a sample of either set to the other
    p99: float  # the 99th percentile over the samples of both sets
    over: float  # the share of samples farther than the threshold given
    where: tuple[float, float] | None  # drawing point of the worst sample
    side: str | None  # whose line it is ("ours" or "occ"): the other drawing lacks it
    # Where to look at what is there (line_oracle): the middle, by length, of the run of
    # samples along the worst sample's line that are all over the threshold. The worst
    # sample is often an end of that run where lines meet (a tangency, a vertex), where
    # a look across the line sees the other lines too.
    probe: tuple[float, float] | None = None


def over_run(polylines: "Polylines", distance: np.ndarray, k: int, threshold: float) -> np.ndarray:
    """The vertices of the run of consecutive samples through sample k, along its
    polyline, that are all farther than threshold."""
    lo = hi = k
    while lo > 0 and polylines.has_next[lo - 1] and distance[lo - 1] > threshold:
        lo -= 1
    while polylines.has_next[hi] and hi + 1 < len(distance) and distance[hi + 1] > threshold:
        hi += 1
    return polylines.vertices[lo:hi + 1]


def middle(polyline: np.ndarray) -> np.ndarray:
    """The vertex nearest the middle of a polyline by length."""
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(polyline, axis=0), axis=1))])
    return polyline[int(np.argmin(np.abs(along - 0.5 * along[-1])))]


def agreement(ours: Polylines, occ: Polylines, ours_allowed: Polylines, occ_allowed: Polylines,
              diagonal: float, threshold: float) -> Agreement:
    """Each sample of `ours` measured against `occ_allowed`, each of `occ` against
    `ours_allowed` (the allowed sets hold the compared set and whatever else a line may
    rightly lie on)."""
    to_occ = distances_to(ours.vertices, occ_allowed) / diagonal
    to_ours = distances_to(occ.vertices, ours_allowed) / diagonal
    both = np.concatenate([to_occ, to_ours])
    if len(both) == 0:
        return Agreement(0.0, 0.0, 0.0, None, None)
    worst = int(np.argmax(both))
    side, drawn, distance, k = ("ours", ours, to_occ, worst) if worst < len(to_occ) else \
        ("occ", occ, to_ours, worst - len(to_occ))
    point = drawn.vertices[k]
    probe = middle(over_run(drawn, distance, k, threshold)) if both[worst] > threshold else point
    # No interpolation between samples: the percentile of a set holding inf stays defined.
    p99 = float(np.percentile(both, PERCENTILE, method="higher"))
    return Agreement(float(both[worst]), p99, float(np.mean(both > threshold)),
                     (float(point[0]), float(point[1])), side, (float(probe[0]), float(probe[1])))
