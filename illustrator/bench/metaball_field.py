"""Wyvill's metaball field written out directly from its definition, for checking the
kernel's hits: the field along a ray in mpmath (exact to the working precision), and
its gradient in numpy (for normals). Nothing here shares the kernel's Bernstein form.

C(x) = (1 - x)^2 (1 - 4x/9) with x = r^2 / R^2 <= 1 (0 beyond): DESIGN.md "Metaballs"
in the squared distance, the same polynomial as its -(4/9)x^3 + (17/9)x^2 - (22/9)x + 1.
"""

from __future__ import annotations

import mpmath
import numpy as np

from ..scene import Metaballs


def field_along_ray(balls: Metaballs, o, d, t) -> mpmath.mpf:
    """sum_i q_i C(|o + t d - c_i|^2 / R_i^2) - threshold, in mpmath at its precision."""
    t = mpmath.mpf(t)
    f = -mpmath.mpf(balls.threshold)
    for c, r, q in zip(balls.centers, balls.radii, balls.densities):
        x = sum((mpmath.mpf(o[k]) + t * mpmath.mpf(d[k]) - mpmath.mpf(c[k])) ** 2 for k in range(3))
        x /= mpmath.mpf(r) ** 2
        if x < 1:
            f += mpmath.mpf(q) * (1 - x) ** 2 * (1 - 4 * x / 9)
    return f


def field_gradient(balls: Metaballs, p: np.ndarray) -> np.ndarray:
    """The field's gradient at the point p (3,): dC/dx = -(1 - x)(22 - 12x)/9, dx/dp = 2m/R^2."""
    m = p - balls.centers
    r2 = balls.radii ** 2
    x = (m * m).sum(-1) / r2
    slope = np.where(x < 1, -(1 - x) * (22 - 12 * x) / 9, 0.0)
    return ((balls.densities * slope * 2 / r2)[:, None] * m).sum(0)
