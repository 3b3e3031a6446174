"""The high-precision referee for curve/curve intersections: Newton's method in mpmath.

Given a candidate (s, t) from any method, ``polish`` moves it to where P(s) and Q(t) are
closest, working with ``PRECISION_DIGITS`` digits on the exact values of the double
control points. A crossing converges quadratically to the true intersection; a touching
point (singular Jacobian) converges linearly, which the damped step still handles; a
spurious candidate ends at a positive minimum distance, which tells it apart.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb

import mpmath

from ..curves import as_homogeneous

PRECISION_DIGITS = 50
# Distances are absolute: the curves of the tests and benches have size about 1.
# A polished pair closer than this is an intersection of the curves as given (exact
# double data): crossings polish to ~1e-50; touching points only to ~1e-25, because
# Gauss-Newton converges linearly at a double root.
INTERSECTION_DISTANCE = 1e-22
# Steps shorter than this mean the polish has converged.
_STEP_CONVERGED = mpmath.mpf(10) ** (-(PRECISION_DIGITS - 5))
_MAX_STEPS = 400


class MpCurve:
    """A (rational) Bezier curve evaluated with mpmath on the exact double control points."""

    def __init__(self, points):
        h = as_homogeneous(points)
        with mpmath.workdps(PRECISION_DIGITS):
            self.n = len(h) - 1
            self.h = [[mpmath.mpf(float(v)) for v in row] for row in h]
            # The hodograph of the homogeneous coordinates (degree n - 1).
            self.dh = [[self.n * (b - a) for a, b in zip(p, q)]
                       for p, q in zip(self.h[:-1], self.h[1:])]

    @staticmethod
    def _bernstein_sum(rows, u):
        n = len(rows) - 1
        acc = [mpmath.mpf(0)] * 3
        for k, row in enumerate(rows):
            b = comb(n, k) * u ** k * (1 - u) ** (n - k)
            acc = [a + b * r for a, r in zip(acc, row)]
        return acc

    def point_and_tangent(self, u):
        """(x, y) and (dx/du, dy/du) at parameter u (an mpf)."""
        x, y, w = self._bernstein_sum(self.h, u)
        if self.n == 0:
            return (x / w, y / w), (mpmath.mpf(0), mpmath.mpf(0))
        dx, dy, dw = self._bernstein_sum(self.dh, u)
        return (x / w, y / w), ((dx * w - x * dw) / w ** 2, (dy * w - y * dw) / w ** 2)

    def point(self, u) -> tuple[float, float]:
        with mpmath.workdps(PRECISION_DIGITS):
            (x, y), _ = self.point_and_tangent(mpmath.mpf(u))
            return float(x), float(y)


@dataclass(frozen=True)
class Polished:
    """Where a candidate (s, t) leads: the closest pair of points nearby."""

    s: float
    t: float
    distance: float  # |P(s) - Q(t)| at the polished parameters

    @property
    def is_intersection(self) -> bool:
        return self.distance <= INTERSECTION_DISTANCE


def distance(P: MpCurve, Q: MpCurve, s: float, t: float) -> float:
    """|P(s) - Q(t)| evaluated in high precision at the given double parameters."""
    with mpmath.workdps(PRECISION_DIGITS):
        (px, py), _ = P.point_and_tangent(mpmath.mpf(s))
        (qx, qy), _ = Q.point_and_tangent(mpmath.mpf(t))
        return float(mpmath.hypot(px - qx, py - qy))


def polish(P: MpCurve, Q: MpCurve, s: float, t: float) -> Polished:
    """Levenberg-Marquardt on F(s, t) = P(s) - Q(t), parameters clamped to [0, 1].

    Clamping keeps the search on the curves as given: a crossing just outside [0, 1]
    ends at the domain's edge with a positive distance, so it is no intersection.

    The damping is what lets touching and spurious candidates settle at a local minimum
    of |F| instead of diverging; at a crossing it fades and the step is Newton's.
    """
    with mpmath.workdps(PRECISION_DIGITS):
        s, t = mpmath.mpf(s), mpmath.mpf(t)
        damping = mpmath.mpf(10) ** -6

        def residual(s, t):
            (px, py), dp = P.point_and_tangent(s)
            (qx, qy), dq = Q.point_and_tangent(t)
            return (px - qx, py - qy), dp, dq

        f, dp, dq = residual(s, t)
        cost = f[0] ** 2 + f[1] ** 2
        for _ in range(_MAX_STEPS):
            # Jacobian columns: dF/ds = P'(s), dF/dt = -Q'(t).
            a11 = dp[0] ** 2 + dp[1] ** 2
            a22 = dq[0] ** 2 + dq[1] ** 2
            a12 = -(dp[0] * dq[0] + dp[1] * dq[1])
            g1 = dp[0] * f[0] + dp[1] * f[1]
            g2 = -(dq[0] * f[0] + dq[1] * f[1])
            d11, d22 = a11 * (1 + damping), a22 * (1 + damping)
            det = d11 * d22 - a12 ** 2
            if det == 0:
                break
            ds = -(d22 * g1 - a12 * g2) / det
            dt = -(d11 * g2 - a12 * g1) / det
            s_new = min(max(s + ds, mpmath.mpf(0)), mpmath.mpf(1))
            t_new = min(max(t + dt, mpmath.mpf(0)), mpmath.mpf(1))
            f_new, dp_new, dq_new = residual(s_new, t_new)
            cost_new = f_new[0] ** 2 + f_new[1] ** 2
            if cost_new <= cost:
                step = max(abs(s_new - s), abs(t_new - t))
                s, t, f, dp, dq, cost = s_new, t_new, f_new, dp_new, dq_new, cost_new
                damping /= 10
                if step < _STEP_CONVERGED or cost == 0:
                    break
            else:
                damping *= 10
                if damping > 1e20:
                    break
        return Polished(float(s), float(t), float(mpmath.sqrt(cost)))


def crossing_sine(P: MpCurve, Q: MpCurve, s: float, t: float) -> float:
    """|sin| of the angle between the tangents P'(s) and Q'(t): 0 where the curves touch."""
    with mpmath.workdps(PRECISION_DIGITS):
        _, dp = P.point_and_tangent(mpmath.mpf(s))
        _, dq = Q.point_and_tangent(mpmath.mpf(t))
        return float(abs(dp[0] * dq[1] - dp[1] * dq[0]) / (mpmath.hypot(*dp) * mpmath.hypot(*dq)))
