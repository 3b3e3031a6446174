"""First hits of a set of rays, as every method of the rays bench reports them, and how
one method's hits are scored against a reference's.

Scoring, per ray of the reference's sample:
- a ray one side hits and the other misses is a mismatch;
- a ray both hit on different surfaces is a mismatch too: a triangle of a face other
  than the reference's face, or, where the two number faces differently (our Scene and
  OCC's shape), a depth further than `SAME_SURFACE` of the diagonal from the reference's;
- on every other ray both hit, the depth error is |t - t_ref| / diagonal and the normal
  error the angle between the normals, in degrees; the records keep the largest of each.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Two hits this close (fraction of the diagonal) along a ray are on the same surface when
# faces cannot be compared by number: a thousand times the exact method's tolerance, a
# hundredth of the finest triangulation's error.
SAME_SURFACE = 1e-6


@dataclass(frozen=True)
class Probe:
    """First hits: `t` (inf for a miss), `face` (-1 for a miss; None when the method's
    numbering is not the reference's), unit outward `normal` (n, 3)."""

    t: np.ndarray
    face: np.ndarray | None
    normal: np.ndarray

    @property
    def hit(self) -> np.ndarray:
        return np.isfinite(self.t)

    def take(self, rays: np.ndarray) -> "Probe":
        face = None if self.face is None else self.face[rays]
        return Probe(self.t[rays], face, self.normal[rays])


@dataclass(frozen=True)
class Score:
    depth_error: float | None  # largest, relative to the diagonal; None: nothing compared
    normal_error: float | None  # largest, degrees
    mismatches: int
    compared: int  # rays both hit on the same surface


def angle_degrees(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angles between rows of a and b, accurate near 0 (atan2 of |a x b| and a . b)."""
    cross = np.linalg.norm(np.cross(a, b), axis=1)
    return np.degrees(np.arctan2(cross, np.einsum("ij,ij->i", a, b)))


def score(method: Probe, reference: Probe, diagonal: float) -> Score:
    both = method.hit & reference.hit
    mismatches = int(np.count_nonzero(method.hit != reference.hit))
    with np.errstate(invalid="ignore"):  # inf - inf where both miss
        depth = np.abs(method.t - reference.t) / diagonal
    if method.face is not None and reference.face is not None:
        same = both & (method.face == reference.face)
    else:
        same = both & (depth <= SAME_SURFACE)
    mismatches += int(np.count_nonzero(both & ~same))
    if not same.any():
        return Score(None, None, mismatches, 0)
    angles = angle_degrees(method.normal[same], reference.normal[same])
    return Score(float(depth[same].max()), float(angles.max()), mismatches,
                 int(np.count_nonzero(same)))
