"""Hidden-line removal: a view of a Scene as visible and hidden lines (DESIGN.md,
"Hidden lines").

1. Candidate lines: the model edges (sharp, smooth, free boundaries and body/body
   intersections; seams left out) as 3D rational segments, projected exactly.
2. Every candidate is split where visibility can change: at its intersections with the
   other candidates whose boxes overlap it in the drawing (fat-line clipping), and at
   the ends of the pieces it shares with them (overlaps).
3. Each piece is classified by a ray from its middle toward the eye: hidden if the ray
   meets a face beyond a small tolerance. Samples at its quarter points guard against
   changes no intersection announced (a piercing through a face, an untraced outline);
   where they disagree, the change is located by bisection and the piece split there.
4. A hidden piece lying on a visible one is dropped (where the intersector found them
   overlapping, and where it lies within a few tolerances of visible lines: line_cover);
   pieces of one kind and visibility are chained end to end into paths.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _kernel
from .curves import DEFAULT_TOLERANCE as CURVE_PARAMETER_TOLERANCE
from .line_cover import drop_hidden_covered
from .lines import KINDS, SMOOTH, Candidates, Lines, model_lines
from .rays import ray_scene
from .scene import Scene
from .silhouettes import silhouette_segments
from .stacked_lines import stacked_groups
from .view import View

# Ray casts toward the eye ignore hits nearer than this fraction of the scene's
# diagonal: the line's own faces meet the ray at its start, and CAD files place
# adjacent faces only within their tolerance (1e-7 of the size is common).
SELF_HIT_TOLERANCE = 1e-6

# A hit on a line's own face nearer than this fraction of the diagonal is the ray
# grazing that face where it starts (see hidden_at); the ray goes on past it, at most
# GRAZE_RETRIES times. For an edge only a hit leaving its face counts as a graze.
OWN_FACE_DISTANCE = 1e-3
GRAZE_RETRIES = 3

# An edge lies off its faces by up to the model's tolerance (STEP files: up to ~1e-6 of
# the size; the face's own tolerance where it states a larger one), on either side: a
# ray from it can enter one of them first, a gap this far (fraction of the diagonal,
# measured from the face) behind the start. The ray then goes on: if the edge is hidden
# it meets the solid's far side, beyond OWN_FACE_DISTANCE.
EDGE_GAP = 1e-5

# Split parameters closer than this (in a segment's parameter) are one.
SPLIT_MERGE = 1e-9

# Samples per piece that check its visibility beyond the middle, and the bisection
# steps locating a change between two of them (2^-30 of the piece; each change bisected
# in sequence in the kernel, all changes in one call).
VISIBILITY_SAMPLES = 4
BISECTION_STEPS = 30

# A span whose drawn extent is below this fraction of the drawing tolerance takes one
# sample, at its middle: a change of visibility inside it does not show. Overlaps of
# edges stacked along the view direction (walls seen from above) end at parameters a
# model tolerance apart, and leave many such slivers (60% of the spans of the Gemini
# mount's top view).
SMALL_SPAN = 1.0

# Clipping steps per pair of lines: a pair that needs more runs within rounding of each
# other for long (see curve_intersect.hpp); 2e4 steps is about 20 ms.
PAIR_ITERATIONS = 20000

# A candidate whose drawing fits in a box this many drawing tolerances across is a
# point in the drawing, no line: an edge seen end-on, a sliver edge. It is left out.
# It would cost the most of any line: rays from an edge seen end-on run along it, on
# its faces' boundaries over its whole length (a continuum of roots, which clipping
# works on to its iteration cap: 0.5 ms a ray on a KiCad part's end-on fillet edges).
POINT_LINE = 1.0

# Below this many pairs of lines whose boxes meet, stacked lines are not grouped
# (stacked_lines.py): grouping and spreading the results to the members cost 0.25 to
# 0.4 ms, against 0.05 ms for the 100 or so pairs of a small part (1,000 pairs take 1
# to 2 ms).
STACK_MIN_PAIRS = 1000

# Chain ends closer than this fraction of the drawing tolerance join.
CHAIN_JOIN = 1.0

# Lines closer than this fraction of the drawing tolerance between two end points
# coincide: the intersector reports them as an overlap. Edges stacked along the view
# direction (the top and bottom edges of a wall seen from above) and an intersection
# curve along an edge coincide in the drawing only within the model's tolerance and the
# importer's fits (up to 5e-6 of the diagonal seen); clipped as distinct curves such a
# pair takes O(1/sqrt(distance)) steps and reaches PAIR_ITERATIONS.
COINCIDENT_LINES = 1.0


@dataclass
class Pieces:
    """Pieces of candidate lines, as arrays: piece k is candidate[k] on [s0[k], s1[k]]."""

    candidate: np.ndarray  # int64
    s0: np.ndarray
    s1: np.ndarray
    visible: np.ndarray  # bool

    def __len__(self) -> int:
        return len(self.candidate)

    def take(self, which: np.ndarray) -> Pieces:
        """The pieces selected by a mask or by indices, in their order."""
        return Pieces(self.candidate[which], self.s0[which], self.s1[which], self.visible[which])

    @staticmethod
    def empty() -> Pieces:
        return Pieces(np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0), np.zeros(0, dtype=bool))


@dataclass
class Chain:
    """Consecutive pieces of one kind and visibility, as 2D homogeneous segments."""

    kind: str
    visible: bool
    body: int
    segments: list[np.ndarray]


@dataclass(frozen=True)
class DrawOptions:
    hidden: bool = False  # draw hidden lines (dashed)
    smooth: bool = False  # draw smooth (tangent) edges
    tolerance: float | None = None  # drawing tolerance in model units (default: relative)


# Default drawing tolerance as a fraction of the scene's diagonal: cubic fits and chain
# joins within it are below what a plotted drawing shows.
RELATIVE_DRAWING_TOLERANCE = 1e-5


@dataclass
class HiddenLines:
    view: View
    chains: list[Chain]
    tolerance: float
    stats: dict = field(default_factory=dict)


def candidates(scene: Scene, view: View, options: DrawOptions, tolerance: float,
               stats: dict | None = None) -> Candidates:
    """The view's candidate lines: the model's edges (smooth ones with options.smooth:
    where not drawn, a line never changes visibility crossing one), the curves where
    bodies pass through each other, and the silhouettes; `stats`, if given, receives
    how the silhouette fit went."""
    model = model_lines(scene)
    if not options.smooth:
        model = model.take(np.flatnonzero(model.kind != SMOOTH))
    silhouettes = silhouette_segments(scene, view, tolerance)
    if stats is not None:
        stats["silhouettes_over_tolerance"] = silhouettes.over_tolerance
        stats["silhouette_worst_error"] = silhouettes.worst_error
    return Lines.concat([model, silhouettes.lines]).projected(view)


def nets_by_size(cands: Candidates, which: np.ndarray, s0: np.ndarray | None = None,
                 s1: np.ndarray | None = None):
    """The projected nets of candidates `which`, one stack per size, so that numpy and
    the kernel treat each degree in one call: yields (positions in `which`, nets (k, size,
    3)), restricted to [s0, s1] (one kernel call per stack) when they are given."""
    for pick, rows in cands.by_size(which):
        nets = cands.points2[rows]
        if s0 is not None:
            nets = _kernel.restrict_batch(nets, np.ascontiguousarray(s0[pick]), np.ascontiguousarray(s1[pick]))
        yield pick, nets


def span_boxes(cands: Candidates, which: np.ndarray, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
    """(n, 4) boxes [x0, y0, x1, y1] of the drawn spans (candidate `which` on [s0, s1]):
    the boxes of their restricted control points, which hold them (in the kernel)."""
    return _kernel.curve_boxes(np.ascontiguousarray(cands.points2, dtype=np.float64), cands.first, cands.size,
                               np.ascontiguousarray(which, dtype=np.int64),
                               np.ascontiguousarray(s0, dtype=np.float64), np.ascontiguousarray(s1, dtype=np.float64))


def _boxes(cands: Candidates) -> np.ndarray:
    """(n, 4) boxes [x0, y0, x1, y1] of the projected candidates."""
    n = len(cands)
    return span_boxes(cands, np.arange(n), np.zeros(n), np.ones(n))


def overlapping_pairs(boxes: np.ndarray, margin: float) -> np.ndarray:
    """Index pairs (i, j) whose boxes meet within margin, each once (a sweep over sorted
    left sides, in the kernel)."""
    return _kernel.box_pairs(np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 4), float(margin))


@dataclass(frozen=True)
class Splits:
    """Split parameters of all candidates, sorted by candidate, then value: candidate
    owners[i] is split at values[i]; each candidate's first value is 0, its last 1."""

    values: np.ndarray
    owners: np.ndarray


def split_parameters(cands: Candidates, pairs: np.ndarray, coincident: float = 0.0):
    """Parameters where each candidate meets another in the drawing (Splits), the
    overlaps (candidate, s0, s1, other, t0, t1) it shares with others (pieces within
    `coincident` of each other; rows of a (k, 6) array), and how many pairs reached
    their iteration cap."""
    owners, values, overlaps, capped = pair_splits(cands, pairs, coincident)
    return sorted_splits(len(cands), owners, values), overlaps, capped


def pair_splits(cands: Candidates, pairs: np.ndarray, coincident: float):
    """What the pairs of candidates find: split parameters as (owners, values), unsorted;
    the overlap rows; how many pairs reached their iteration cap."""
    if not len(pairs):
        return np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros((0, 6)), 0
    # A pair running within `coincident` of each other over a stretch whose ends are
    # not curve ends (the curves part gradually) can still reach the cap: what it found
    # still splits, and the visibility samples find any change it missed.
    point_pair, st, overlap_pair, ov, status = _kernel.intersect_curve_pairs(
        cands.points2, cands.first, cands.size, np.ascontiguousarray(pairs, dtype=np.int64),
        CURVE_PARAMETER_TOLERANCE, PAIR_ITERATIONS, float(coincident))
    i_of, j_of = pairs[point_pair, 0], pairs[point_pair, 1]
    oi, oj = pairs[overlap_pair, 0], pairs[overlap_pair, 1]
    owners = np.concatenate([i_of, j_of, oi, oi, oj, oj])
    values = np.concatenate([st[:, 0], st[:, 1], ov[:, 0], ov[:, 1], ov[:, 2], ov[:, 3]])
    overlaps = np.column_stack([oi, ov[:, 0], ov[:, 1], oj, ov[:, 2], ov[:, 3]]).astype(np.float64)
    return owners, values, overlaps, int(np.count_nonzero(status))


def sorted_splits(n: int, owners: np.ndarray, values: np.ndarray) -> Splits:
    """Every one of n candidates' own ends and the values found on it, sorted by
    candidate and value, values within SPLIT_MERGE of the one before merged (in the
    kernel)."""
    values, owners = _kernel.sorted_splits(n, np.ascontiguousarray(owners, dtype=np.int64),
                                           np.ascontiguousarray(values, dtype=np.float64), SPLIT_MERGE)
    return Splits(values, owners)


def stacked_split_parameters(cands: Candidates, boxes: np.ndarray, tolerance: float):
    """split_parameters of the candidates (boxes: their drawings' boxes), with each stack
    of candidates that are one curve in the drawing intersected once (stacked_lines):
    (Splits, overlaps, capped pairs, pairs intersected). The pairs of all candidates
    are counted first: few of them are not worth grouping."""
    coincident = COINCIDENT_LINES * tolerance
    pairs = overlapping_pairs(boxes, tolerance)
    groups = stacked_groups(cands, tolerance, boxes) if len(pairs) >= STACK_MIN_PAIRS else None
    if groups is None or groups.trivial:
        return (*split_parameters(cands, pairs, coincident), len(pairs))
    pairs = overlapping_pairs(boxes[groups.reps], tolerance)
    owners, values, overlaps, capped = pair_splits(cands.take(groups.reps), pairs, coincident)
    splits = sorted_splits(len(cands), *groups.splits(owners, values))
    return splits, groups.overlaps(overlaps), capped, len(pairs)


def hidden_at(scene: Scene, view: View, points: np.ndarray, own: np.ndarray,
              diagonal: float, leaving: np.ndarray | None = None) -> np.ndarray:
    """Is each model point hidden: does a ray from it toward the eye meet a face?

    A ray from a silhouette point is tangent to its face, and rounding finds that face
    again close to the start. A hit on the point's own face nearer than
    OWN_FACE_DISTANCE is such a graze, and the ray goes on from just past it.

    An edge lies on its faces only within the model's tolerance: where the ray leaves
    the edge at a shallow angle to one of them, it can start just inside the solid and
    cross that face on its way out. A hit near the start on one of the point's
    `leaving` faces (an edge's faces: (n, 2), -1 padded) whose outward normal faces the
    eye is such a crossing. Started just outside, the ray can cross one of them on its
    way in: a hit on one whose tangent plane passes within EDGE_GAP of the start (or
    within the face's own tolerance, if larger) is that, and the ray goes on to what
    lies beyond. So is a hit, at any distance, on one the ray runs along (the face seen
    edge-on, the ray in it: the intersector meets it anywhere, tangent; its plane within
    the face's own tolerance of the start). A hit on one whose plane passes farther from
    the start (the face curving over the edge, the ray skimming through the solid) hides.

    Most points are hidden by some face far from any graze, so a first pass takes any
    hit (cheaper than the nearest); only rays whose hit found was a graze are asked
    again for their nearest hits, graze by graze (all of it in the kernel,
    visibility.hpp). `own` holds each point's own face (a silhouette's), -1 for none."""
    if len(points) == 0 or scene.patch_count == 0:
        return np.zeros(len(points), dtype=bool)
    if leaving is None:
        leaving = np.full((len(points), 2), -1, dtype=np.int64)
    hidden = ray_scene(scene).hidden_toward_eye(
        np.ascontiguousarray(points, dtype=np.float64), _toward_eye(view),
        np.ascontiguousarray(own, dtype=np.int64), np.ascontiguousarray(leaving, dtype=np.int64),
        *_graze_rule(diagonal))
    return hidden.astype(bool)


def _toward_eye(view: View) -> np.ndarray:
    return np.ascontiguousarray(-view.direction, dtype=np.float64)


def _graze_rule(diagonal: float) -> tuple[float, float, float, int]:
    """hidden_at's distances (start, graze reach, edge gap) for a scene of this size, and
    the graze retries."""
    diagonal = max(diagonal, np.finfo(float).tiny)
    return SELF_HIT_TOLERANCE * diagonal, OWN_FACE_DISTANCE * diagonal, EDGE_GAP * diagonal, GRAZE_RETRIES


@dataclass(frozen=True)
class SegmentRows:
    """The candidates' 3D control points stacked for the kernel: candidate c is rows
    first[c] .. first[c] + size[c] of nets (w x, w y, w z, w)."""

    nets: np.ndarray
    first: np.ndarray
    size: np.ndarray

    @staticmethod
    def of(cands: Lines) -> SegmentRows:
        return SegmentRows(np.ascontiguousarray(cands.points3, dtype=np.float64), cands.first, cands.size)

    def hidden(self, scene: Scene, view: View, which: np.ndarray, s: np.ndarray, own: np.ndarray,
               leaving: np.ndarray, diagonal: float) -> np.ndarray:
        """hidden_at the points of candidates `which` at parameters s, evaluated in the
        kernel (de Casteljau, as Lines.points_at). Points asked in order along their lines are
        cheaper: the kernel searches the sub-patch that hid one point first for the next
        (visibility.hpp, hint), with the same answers."""
        if len(which) == 0 or scene.patch_count == 0:
            return np.zeros(len(which), dtype=bool)
        hidden = ray_scene(scene).hidden_on_segments(
            self.nets, self.first, self.size, np.ascontiguousarray(which, dtype=np.int64),
            np.ascontiguousarray(s, dtype=np.float64), _toward_eye(view),
            np.ascontiguousarray(own, dtype=np.int64), np.ascontiguousarray(leaving, dtype=np.int64),
            *_graze_rule(diagonal))
        return hidden.astype(bool)

    def bisect(self, scene: Scene, view: View, which: np.ndarray, lo: np.ndarray, hi: np.ndarray,
               hidden_lo: np.ndarray, own: np.ndarray, leaving: np.ndarray, diagonal: float):
        """BISECTION_STEPS bisections of every interval [lo, hi] of candidates `which`
        whose ends differ in visibility (hidden_lo at lo): the brackets (lo, hi), each
        change bisected in sequence in the kernel (one ray per step), all in one call."""
        if len(which) == 0 or scene.patch_count == 0:
            return lo.copy(), hi.copy()
        return ray_scene(scene).bisect_changes(
            self.nets, self.first, self.size, np.ascontiguousarray(which, dtype=np.int64),
            np.ascontiguousarray(lo, dtype=np.float64), np.ascontiguousarray(hi, dtype=np.float64),
            np.ascontiguousarray(hidden_lo, dtype=np.uint8), _toward_eye(view),
            np.ascontiguousarray(own, dtype=np.int64), np.ascontiguousarray(leaving, dtype=np.int64),
            *_graze_rule(diagonal), BISECTION_STEPS)


def span_extents(cands: Candidates, which: np.ndarray, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
    """The diagonal of the box of each drawn span (candidate `which` on [s0, s1])."""
    boxes = span_boxes(cands, which, s0, s1)
    return np.hypot(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1])


def classify(scene: Scene, view: View, cands: Candidates, splits: Splits,
             tolerance: float | None = None) -> Pieces:
    """Visibility of every piece, with pieces split where samples disagree; spans drawn
    smaller than SMALL_SPAN times the tolerance (default: the relative drawing
    tolerance) take one sample."""
    # The scene's size, once: every batch of rays below is scaled by it.
    diagonal = scene.diagonal()
    if tolerance is None:
        tolerance = RELATIVE_DRAWING_TOLERANCE * max(diagonal, 1e-300)
    own_face, edge_face = cands.own, cands.leaving
    # The spans between consecutive split parameters of each candidate.
    values, owners = splits.values, splits.owners
    inner = owners[1:] == owners[:-1]
    span_c, span_a, span_b = owners[:-1][inner], values[:-1][inner], values[1:][inner]
    if not len(span_c):
        return Pieces.empty()
    # Quarter-point samples of every span, in one batch of rays; a small span's middle
    # stands for all of its samples.
    fractions = np.linspace(0.0, 1.0, VISIBILITY_SAMPLES + 2)[1:-1]
    sample_s = span_a[:, None] + (span_b - span_a)[:, None] * fractions[None, :]
    small = span_extents(cands, span_c, span_a, span_b) < SMALL_SPAN * tolerance
    sample_s[small] = 0.5 * (span_a[small] + span_b[small])[:, None]
    asked = np.ones(sample_s.shape, dtype=bool)
    asked[small, 1:] = False
    sample_c = np.repeat(span_c, len(fractions)).reshape(sample_s.shape)[asked]
    rows = SegmentRows.of(cands)
    hidden = np.empty(sample_s.shape, dtype=bool)
    hidden[asked] = rows.hidden(scene, view, sample_c, sample_s[asked], own_face[sample_c],
                                edge_face[sample_c], diagonal)
    hidden[small, 1:] = hidden[small, :1]
    # Where neighbouring samples disagree, bisect all such intervals together.
    change_span, change_k = np.nonzero(hidden[:, 1:] != hidden[:, :-1])
    c = span_c[change_span]
    lo, hi = rows.bisect(scene, view, c, sample_s[change_span, change_k], sample_s[change_span, change_k + 1],
                         hidden[change_span, change_k], own_face[c], edge_face[c], diagonal)
    # Pieces start at their span's start and at each cut, in order along the span (cuts
    # lie inside their span); each ends where the next starts, the last at the span's end.
    spans = len(span_c)
    start_span = np.concatenate([np.arange(spans), change_span])
    start_s = np.concatenate([span_a, 0.5 * (lo + hi)])
    start_hidden = np.concatenate([hidden[:, 0], hidden[change_span, change_k + 1]])
    is_cut = np.concatenate([np.zeros(spans, dtype=bool), np.ones(len(change_span), dtype=bool)])
    order = np.lexsort((start_hidden, start_s, is_cut, start_span))
    start_span, start_s, start_hidden = start_span[order], start_s[order], start_hidden[order]
    end_s = span_b[start_span]
    same_span = start_span[1:] == start_span[:-1]
    end_s[:-1][same_span] = start_s[1:][same_span]
    return Pieces(span_c[start_span], start_s, end_s, ~start_hidden)


def drop_hidden_under_visible(pieces: Pieces, overlaps: np.ndarray) -> Pieces:
    """A hidden piece inside an overlap with a visible piece of another line is the same
    line in the drawing: drawn once, as visible. The overlap maps parameters of one line
    monotonically onto the other; the piece's middle is mapped linearly, which decides
    containment except within rounding of the overlap's ends (in the kernel,
    hidden_under_visible.hpp)."""
    if not len(overlaps) or pieces.visible.all():
        return pieces
    drop = _kernel.hidden_under_visible(
        np.ascontiguousarray(pieces.candidate, dtype=np.int64), np.ascontiguousarray(pieces.s0, dtype=np.float64),
        np.ascontiguousarray(pieces.s1, dtype=np.float64), np.ascontiguousarray(pieces.visible, dtype=np.uint8),
        np.ascontiguousarray(overlaps, dtype=np.float64).reshape(-1, 6), SPLIT_MERGE)
    return pieces.take(drop == 0)


def chain_pieces(cands: Candidates, pieces: Pieces, join: float) -> list[Chain]:
    """Pieces merged along their candidate, then joined end to end into chains of one
    kind, visibility and body (the greedy endpoint walk in the kernel, chain_join.hpp)."""
    if not len(pieces):
        return []
    cand, s0, s1, visible = pieces.candidate, pieces.s0, pieces.s1, pieces.visible
    # Merge consecutive pieces of one candidate with equal visibility.
    order = np.lexsort((s0, cand))
    cand, s0, s1, visible = cand[order], s0[order], s1[order], visible[order]
    joins_last = np.zeros(len(cand), dtype=bool)
    joins_last[1:] = (cand[1:] == cand[:-1]) & (visible[1:] == visible[:-1]) & \
        (np.abs(s1[:-1] - s0[1:]) <= SPLIT_MERGE)
    starts = np.flatnonzero(~joins_last)
    ends = np.concatenate([starts[1:], [len(cand)]]) - 1
    cand, visible, s0, s1 = cand[starts], visible[starts], s0[starts], s1[ends]
    segments = [None] * len(cand)
    ends2 = np.empty((len(cand), 4))
    for pick, nets in nets_by_size(cands, cand, s0, s1):
        ends2[pick, :2] = nets[:, 0, :2] / nets[:, 0, 2:]
        ends2[pick, 2:] = nets[:, -1, :2] / nets[:, -1, 2:]
        for k, net in zip(pick.tolist(), nets):
            segments[k] = net
    # Groups of one kind, visibility and body, numbered in order of first appearance.
    # One integer per (kind, visible, body), in that order of significance: np.unique on
    # it numbers the groups as on the rows, at a fraction of the cost of rows.
    body = cands.body[cand] - cands.body[cand].min()
    keys = (cands.kind[cand] * 2 + visible) * (int(body.max()) + 1) + body
    _, first_of, group = np.unique(keys, return_index=True, return_inverse=True)
    rank = np.empty(len(first_of), dtype=np.int64)
    rank[np.argsort(first_of, kind="stable")] = np.arange(len(first_of))
    group = rank[group.reshape(-1)]
    link_piece, link_reversed, chain_first = _kernel.join_chains(
        np.ascontiguousarray(ends2), np.ascontiguousarray(group), float(join))
    chains = []
    heads = link_piece[chain_first[:-1]]
    head_kind, head_body = cands.kind[cand[heads]].tolist(), cands.body[cand[heads]].tolist()
    link_piece, link_reversed, head_visible = link_piece.tolist(), link_reversed.tolist(), visible[heads].tolist()
    for c, (a, b) in enumerate(zip(chain_first[:-1].tolist(), chain_first[1:].tolist())):
        chains.append(Chain(KINDS[head_kind[c]], head_visible[c], head_body[c],
                            [segments[k][::-1] if r else segments[k]
                             for k, r in zip(link_piece[a:b], link_reversed[a:b])]))
    return chains


def hidden_lines(scene: Scene, view: View, options: DrawOptions = DrawOptions()) -> HiddenLines:
    """The visible (and, with options.hidden, hidden) lines of the scene in the view."""
    import time

    times = {}
    start = time.perf_counter()
    tolerance = options.tolerance or RELATIVE_DRAWING_TOLERANCE * max(scene.diagonal(), 1e-300)
    fit = {}
    cands = candidates(scene, view, options, tolerance, fit)
    times["candidates"] = time.perf_counter() - start
    boxes = _boxes(cands)
    lines = np.hypot(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1]) >= POINT_LINE * tolerance
    cands, boxes = cands.take(lines), boxes[lines]
    splits, overlaps, capped, pairs = stacked_split_parameters(cands, boxes, tolerance)
    times["split"] = time.perf_counter() - start
    pieces = classify(scene, view, cands, splits, tolerance) if cands else Pieces.empty()
    times["visibility"] = time.perf_counter() - start
    pieces = drop_hidden_under_visible(pieces, overlaps)
    if options.hidden:
        pieces = drop_hidden_covered(cands, pieces, tolerance)
    else:
        pieces = pieces.take(pieces.visible)
    chains = chain_pieces(cands, pieces, CHAIN_JOIN * tolerance)
    times["chain"] = time.perf_counter() - start
    stats = {"candidates": len(cands), "pairs": pairs, "capped_pairs": capped,
             "pieces": len(pieces),
             "chains": len(chains), **fit, "seconds": times}
    return HiddenLines(view, chains, tolerance, stats)
