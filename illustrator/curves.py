"""Intersections of planar (rational) Bezier curves, by fat-line clipping."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _kernel

# Default parameter tolerance: clipping stops below it and a Newton step polishes the
# pair, so reported parameters carry nearly full precision.
DEFAULT_TOLERANCE = 1e-12


@dataclass(frozen=True)
class CurveIntersections:
    """What two curves P(s), Q(t) on [0, 1] have in common.

    ``s``, ``t``: parameters of the isolated intersection points, ordered by ``s``.
    ``tangent``: True where the curves touch (parallel tangents) rather than cross.
    ``overlaps``: shape (k, 2, 2); ``overlaps[i] = [[s0, s1], [t0, t1]]`` says that
    P on [s0, s1] and Q between t0 and t1 are the same curve, with P(s0) = Q(t0) and
    P(s1) = Q(t1) (so t1 < t0 when the curves run in opposite directions). Points inside
    an overlap are not repeated in ``s``/``t``.
    ``iterations``: clipping steps the kernel took.
    """

    s: np.ndarray
    t: np.ndarray
    tangent: np.ndarray
    overlaps: np.ndarray
    iterations: int

    def __len__(self) -> int:
        return len(self.s)


def as_homogeneous(points, name: str = "curve") -> np.ndarray:
    """Control points (k, 2), or (k, 3) homogeneous (w x, w y, w), as (k, 3) floats;
    InvalidInputError naming the curve and the control point when they are unusable."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[0] < 1 or p.shape[1] not in (2, 3):
        raise _kernel.InvalidInputError(
            f"{name}: control points must have shape (k, 2) or (k, 3), got {p.shape}")
    if p.shape[0] < 2:
        raise _kernel.InvalidInputError(f"{name}: a curve needs at least 2 control points")
    bad = np.flatnonzero(~np.isfinite(p).all(axis=1))
    if bad.size:
        raise _kernel.InvalidInputError(
            f"{name}: control point {bad[0]} has a NaN or infinite coordinate: {p[bad[0]].tolist()}")
    if p.shape[1] == 2:
        p = np.concatenate([p, np.ones((p.shape[0], 1))], axis=1)
    bad = np.flatnonzero(p[:, 2] <= 0)
    if bad.size:
        raise _kernel.InvalidInputError(
            f"{name}: control point {bad[0]} has weight {p[bad[0], 2]:g}; weights must be positive")
    return np.ascontiguousarray(p)


def intersect_curves(P, Q, tol: float | None = None) -> CurveIntersections:
    """All intersections of the Bezier curves P(s) and Q(t), s, t in [0, 1].

    P and Q are control points of shape (k, 2) for polynomial curves, or (k, 3)
    homogeneous (w x, w y, w) with positive weights for rational curves; degrees from 1
    up to ``illustrator.MAX_DEGREE``. ``tol`` is the parameter accuracy wanted
    (default 1e-12).

    Transversal crossings converge quadratically. Tangential intersections are found and
    flagged: their position along the curves is only defined to about sqrt(eps) by the
    data, and is refined to where the curves are closest. Overlapping pieces of one
    curve are reported as parameter intervals in ``overlaps``.

    Raises ``InvalidInputError`` (a ``ValueError``) for badly shaped, NaN or infinite
    input or a non-positive weight, ``DegreeTooHighError`` above the degree limit, and
    ``IterationCapError`` if the iteration cap ends the search.
    """
    p = as_homogeneous(P, "P")
    q = as_homogeneous(Q, "Q")
    tolerance = DEFAULT_TOLERANCE if tol is None else float(tol)
    s, t, tangent, _, overlaps, _, iterations = _kernel.intersect_curves_batch(
        p[None], q[None], np.array([tolerance]))
    return CurveIntersections(s=s, t=t, tangent=tangent.astype(bool),
                              overlaps=overlaps.reshape(-1, 2, 2), iterations=int(iterations[0]))
