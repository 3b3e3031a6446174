"""Hidden pieces lying under visible lines in the drawing (DESIGN.md, "Hidden lines": a
hidden line under a visible one is not drawn twice).

The overlaps the curve intersector reports (hlr.drop_hidden_under_visible) catch one
line met by another along a stretch, but not every pair of lines that coincide in the
drawing: an edge and its mirror image behind it (the rounded end of a keyway seen from
the side: both halves of one closed edge project onto one curve, and the pair reaches
its clipping cap), a cylinder's silhouette and the tangent edge it runs along, one
line found from two patches. Here a hidden piece is dropped when points along it all
lie within COVER of the visible lines, measured on polylines that follow the visible
pieces within a fraction of that distance.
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


def nearest_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point q (k, 2) to the nearest of the segments a-b (m, 2)."""
    ab = b - a
    aq = q[:, None, :] - a[None, :, :]
    f = np.einsum("kmj,mj->km", aq, ab) / np.maximum(np.einsum("mj,mj->m", ab, ab), np.finfo(float).tiny)
    foot = a[None] + np.clip(f, 0.0, 1.0)[..., None] * ab[None]
    return np.min(np.linalg.norm(foot - q[:, None, :], axis=2), axis=1)


def _runs(pieces, visible: bool) -> list[tuple[int, float, float]]:
    """Consecutive pieces of one candidate and visibility, merged: (candidate, s0, s1)."""
    out = []
    for p in sorted((p for p in pieces if p.visible == visible), key=lambda p: (p.candidate, p.s0)):
        if out and out[-1][0] == p.candidate and p.s0 <= out[-1][2]:
            out[-1] = (p.candidate, out[-1][1], max(out[-1][2], p.s1))
        else:
            out.append((p.candidate, p.s0, p.s1))
    return out


def drop_hidden_covered(cands, pieces, tolerance: float):
    """The pieces without the hidden ones lying under visible lines (within COVER
    drawing tolerances at COVER_SAMPLES points along them)."""
    hidden = [p for p in pieces if not p.visible]
    if not hidden:
        return pieces
    cover = COVER * tolerance
    lines = [flatten(restrict(cands[c].points2, s0, s1), FLATTEN * cover) for c, s0, s1 in _runs(pieces, True)]
    if not lines:
        return pieces
    boxes = np.array([np.concatenate([p.min(axis=0), p.max(axis=0)]) for p in lines])
    fractions = np.linspace(0.0, 1.0, COVER_SAMPLES + 2)[1:-1]
    dropped = set()
    for k, p in enumerate(hidden):
        q = evaluate(cands[p.candidate].points2, p.s0 + (p.s1 - p.s0) * fractions)
        lo, hi = q.min(axis=0) - cover, q.max(axis=0) + cover
        near = np.flatnonzero(np.all(boxes[:, :2] <= hi, axis=1) & np.all(boxes[:, 2:] >= lo, axis=1))
        if len(near) == 0:
            continue
        a = np.concatenate([lines[i][:-1] for i in near])
        b = np.concatenate([lines[i][1:] for i in near])
        if np.all(nearest_distance(q, a, b) <= cover):
            dropped.add(id(p))
    return [p for p in pieces if id(p) not in dropped]
