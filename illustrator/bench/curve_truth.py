"""The true intersections of a curve pair, decided from everyone's candidates, and the
distance between two sets of intersection parameters.

No method is trusted to be complete: the candidates of every method under comparison,
plus those of a fine polyline of each curve (a method that shares nothing with clipping
or with OCC), are polished in high precision; the polished pairs that are intersections
of the curves as given make up the truth.
"""

from __future__ import annotations

import math
from math import comb

import numpy as np

from ..curves import as_homogeneous
from .curve_reference import MpCurve, polish

# Two reported points are the same intersection if both parameters agree this well.
PARAMETER_AGREEMENT = 1e-10
# Polished intersections closer than this in both parameters are one intersection.
_SAME_ROOT = 1e-13
POLYLINE_SEGMENTS = 64


def _polyline(points, segments: int) -> np.ndarray:
    h = as_homogeneous(points)
    n = len(h) - 1
    u = np.linspace(0.0, 1.0, segments + 1)[:, None]
    k = np.arange(n + 1)[None, :]
    basis = np.array([comb(n, i) for i in range(n + 1)]) * u ** k * (1 - u) ** (n - k)
    xyw = basis @ h
    return xyw[:, :2] / xyw[:, 2:]


def polyline_candidates(P, Q, segments: int = POLYLINE_SEGMENTS) -> list[tuple[float, float]]:
    """(s, t) where the polylines through ``segments`` + 1 points of P and of Q cross
    (each segment pair solved as two lines, slightly extended so that crossings near
    a vertex are not lost between neighbours)."""
    a, b = _polyline(P, segments), _polyline(Q, segments)
    da = (a[1:] - a[:-1])[:, None, :]
    db = (b[1:] - b[:-1])[None, :, :]
    r = b[:-1][None, :, :] - a[:-1][:, None, :]
    det = da[..., 0] * (-db[..., 1]) + db[..., 0] * da[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (r[..., 0] * (-db[..., 1]) + db[..., 0] * r[..., 1]) / det
        y = (da[..., 0] * r[..., 1] - da[..., 1] * r[..., 0]) / det
    near = (det != 0) & (x > -0.5) & (x < 1.5) & (y > -0.5) & (y < 1.5)
    i, j = np.nonzero(near)
    s = np.clip((i + x[i, j]) / segments, 0.0, 1.0)
    t = np.clip((j + y[i, j]) / segments, 0.0, 1.0)
    return list(zip(s.tolist(), t.tolist()))


def true_intersections(P, Q, candidates, polyline: bool = True) -> np.ndarray:
    """The distinct intersections, shape (k, 2) as (s, t) ordered by s, that the given
    candidates (and, if ``polyline``, the polyline candidates) polish to."""
    mp, mq = MpCurve(P), MpCurve(Q)
    found: list[tuple[float, float]] = []
    extra = polyline_candidates(P, Q) if polyline else []
    for s, t in list(candidates) + extra:
        p = polish(mp, mq, float(s), float(t))
        if p.is_intersection and not any(
                abs(p.s - a) <= _SAME_ROOT and abs(p.t - b) <= _SAME_ROOT for a, b in found):
            found.append((p.s, p.t))
    return np.array(sorted(found), dtype=np.float64).reshape(-1, 2)


def parameter_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Hausdorff distance between two sets of (s, t), in the max norm of parameters.

    Every point of one set is compared with the nearest of the other, so a missed or a
    spurious point shows as a large distance; infinite if just one set is empty.
    """
    a, b = np.asarray(a).reshape(-1, 2), np.asarray(b).reshape(-1, 2)
    if len(a) == 0 or len(b) == 0:
        return 0.0 if len(a) == len(b) else math.inf
    d = np.max(np.abs(a[:, None, :] - b[None, :, :]), axis=2)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def same_intersections(a: np.ndarray, b: np.ndarray, tol: float = PARAMETER_AGREEMENT) -> bool:
    """True if a and b pair off one to one with both parameters within ``tol``."""
    a, b = np.asarray(a).reshape(-1, 2), np.asarray(b).reshape(-1, 2)
    return len(a) == len(b) and parameter_distance(a, b) <= tol
