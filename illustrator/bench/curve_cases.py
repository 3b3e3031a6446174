"""Reproducible families of curve pairs shared by the curve tests and the curves bench.

Every family returns two arrays P, Q of shape (n, k, 3): homogeneous control points
(w x, w y, w), one pair per row, the same degree across a family so that a family is one
kernel batch. Control points lie in the unit square, so pairs intersect often and
distances are on a scale of 1.
"""

from __future__ import annotations

import numpy as np

WEIGHT_RANGE = (0.5, 2.0)


def homogeneous(cartesian: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """(..., k, 2) points and (..., k) weights as (..., k, 3) homogeneous points."""
    if weights is None:
        weights = np.ones(cartesian.shape[:-1])
    return np.concatenate([cartesian * weights[..., None], weights[..., None]], axis=-1)


def random_curves(rng: np.random.Generator, n: int, degree: int,
                  rational: bool) -> np.ndarray:
    """n curves with control points uniform in the unit square (weights uniform in
    ``WEIGHT_RANGE`` if rational)."""
    points = rng.random((n, degree + 1, 2))
    weights = rng.uniform(*WEIGHT_RANGE, size=(n, degree + 1)) if rational else None
    return homogeneous(points, weights)


def random_pairs(n: int, degree_p: int, degree_q: int, rational: bool,
                 seed: int) -> tuple[np.ndarray, np.ndarray]:
    """n random pairs in the unit square; every other pair is made to cross.

    Two random curves in one square miss each other about half of the time. In the
    even-numbered pairs P runs from the left edge to the right edge and Q from the bottom
    edge to the top edge, so they must cross at least once; the odd-numbered pairs stay
    fully random, so that pairs without intersections are tested too.
    """
    rng = np.random.default_rng(seed)
    P = random_curves(rng, n, degree_p, rational)
    Q = random_curves(rng, n, degree_q, rational)
    spanning = slice(0, n, 2)
    for curve, axis in ((P, 0), (Q, 1)):
        # End points onto opposite edges: coordinate 0 and 1 (homogeneous w x = w).
        curve[spanning, 0, axis] = 0.0
        curve[spanning, -1, axis] = curve[spanning, -1, 2]
    return P, Q


def tangent_pairs(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n cubics each touching a line at a point known exactly; also returns (s, t) there.

    The cubic's y control values are (3b, -b, -b, 3b) + c: y(1/2) = c and y'(1/2) = 0
    hold exactly in binary arithmetic, so the line y = c touches the curve at s = 1/2
    (a double root, not a near miss). The x values are random and increasing; the line's
    ends are random too, and t is where x(1/2) falls between them. All inputs are
    multiples of 2^-20 so that x(1/2) and t are computed without rounding.
    """
    rng = np.random.default_rng(seed)
    grid = 2.0 ** 20

    def on_grid(a):
        return np.round(a * grid) / grid

    b = on_grid(rng.uniform(0.05, 0.25, n))
    c = on_grid(rng.uniform(0.0, 0.5, n))
    x = on_grid(np.sort(rng.random((n, 4)), axis=1))
    x[:, 3] = np.maximum(x[:, 3], x[:, 0] + 0.25)
    y = np.stack([3 * b, -b, -b, 3 * b], axis=1) + c[:, None]
    cubic = np.stack([x, y], axis=2)
    x_touch = (x[:, 0] + 3 * x[:, 1] + 3 * x[:, 2] + x[:, 3]) / 8
    # Line ends chosen so that t = (x_touch - x0) / (x1 - x0) is a multiple of 1/8.
    t_touch = rng.integers(1, 8, n) / 8
    length = on_grid(rng.uniform(0.5, 1.0, n))
    x0 = x_touch - t_touch * length
    line = np.stack([np.stack([x0, c], axis=1), np.stack([x0 + length, c], axis=1)], axis=1)
    return homogeneous(cubic), homogeneous(line), np.stack([np.full(n, 0.5), t_touch], axis=1)


def monotone_cubics(rng: np.random.Generator, n: int) -> np.ndarray:
    """n cubics whose x control values strictly increase, so x(s) is strictly monotone:
    no chord of such a curve is vertical."""
    x = np.sort(rng.random((n, 4)), axis=1) + np.arange(4) * 0.05
    return np.stack([x, rng.random((n, 4))], axis=2)


def near_parallel_pairs(n: int, gap: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """n monotone cubics, each against a copy of itself moved up by ``gap``.

    P(s) = Q(t) would need a vertical chord of P of length ``gap``; there is none, so
    the pairs do not intersect, although they stay ``gap`` apart along their length
    (the translated control points carry rounding of ~1e-16, far below ``gap``).
    """
    P = monotone_cubics(np.random.default_rng(seed), n)
    Q = P.copy()
    Q[:, :, 1] += gap
    return homogeneous(P), homogeneous(Q)


def small_angle_pairs(n: int, slope: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """n monotone cubics, each against itself sheared by y -> y + slope (x - x(1/2)).

    The shear is affine, so applying it to the control points shears the curve; the two
    meet only where x = x(1/2), i.e. at s = t near 1/2 (rounding of the sheared points
    moves the crossing by about 1e-16 / slope), crossing at an angle of about ``slope``.
    """
    P = monotone_cubics(np.random.default_rng(seed), n)
    x_middle = (P[:, 0, 0] + 3 * P[:, 1, 0] + 3 * P[:, 2, 0] + P[:, 3, 0]) / 8
    Q = P.copy()
    Q[:, :, 1] += slope * (P[:, :, 0] - x_middle[:, None])
    return homogeneous(P), homogeneous(Q)
