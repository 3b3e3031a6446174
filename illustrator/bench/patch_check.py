"""The high-precision referee for ray/patch hits: Newton's method in mpmath.

A hit (patch, s, t, depth) from any method is refined to the exact root of
S(s, t) = o + depth d on the exact double control points, at `PRECISION_DIGITS` digits.
A simple hit converges quadratically from a double-precision start; what comes out is
the true depth and the true outward normal at that point of that patch. (Whether the
hit is the *first* one along the ray is not this referee's question.)
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from math import comb

import mpmath
import numpy as np

from .ray_compare import Probe, Score, score

PRECISION_DIGITS = 50
# Newton has converged when its step is this small; it stops after _MAX_STEPS regardless.
_STEP_CONVERGED = mpmath.mpf(10) ** (-(PRECISION_DIGITS - 10))
_MAX_STEPS = 40


def _bernstein(n: int, x):
    return [comb(n, k) * x**k * (1 - x) ** (n - k) for k in range(n + 1)]


def _d_bernstein(n: int, x):
    """Derivatives of the degree-n Bernstein polynomials at x."""
    if n == 0:
        return [mpmath.mpf(0)]
    lower = _bernstein(n - 1, x) + [mpmath.mpf(0)]
    return [n * ((lower[k - 1] if k else 0) - lower[k]) for k in range(n + 1)]


class MpPatch:
    """A rational tensor-product Bezier patch (m+1, n+1, 4) homogeneous, in mpmath."""

    def __init__(self, control_points: np.ndarray):
        with mpmath.workdps(PRECISION_DIGITS):
            self.m, self.n = control_points.shape[0] - 1, control_points.shape[1] - 1
            self.h = [[[mpmath.mpf(float(c)) for c in point] for point in row]
                      for row in control_points]

    def _sum(self, bs, bt):
        acc = [mpmath.mpf(0)] * 4
        for i, bi in enumerate(bs):
            for j, bj in enumerate(bt):
                w = bi * bj
                acc = [a + w * c for a, c in zip(acc, self.h[i][j])]
        return acc

    def point_and_derivatives(self, s, t):
        """S, dS/ds, dS/dt at (s, t) as 3-vectors of mpf."""
        bs, bt = _bernstein(self.m, s), _bernstein(self.n, t)
        h = self._sum(bs, bt)
        hs = self._sum(_d_bernstein(self.m, s), bt)
        ht = self._sum(bs, _d_bernstein(self.n, t))
        w = h[3]
        point = [c / w for c in h[:3]]
        ds = [(hs[k] * w - h[k] * hs[3]) / w**2 for k in range(3)]
        dt = [(ht[k] * w - h[k] * ht[3]) / w**2 for k in range(3)]
        return point, ds, dt


@dataclass(frozen=True)
class RefinedHit:
    depth: float
    normal: np.ndarray  # unit ds x dt (the caller orients it)
    converged: bool


def refine(patch: MpPatch, origin, direction, s: float, t: float, depth: float) -> RefinedHit:
    """Newton on S(s, t) - o - depth d = 0 from the given start."""
    with mpmath.workdps(PRECISION_DIGITS):
        o = [mpmath.mpf(float(c)) for c in origin]
        d = [mpmath.mpf(float(c)) for c in direction]
        x = mpmath.matrix([s, t, depth])
        converged = False
        for _ in range(_MAX_STEPS):
            point, ds, dt = patch.point_and_derivatives(x[0], x[1])
            residual = mpmath.matrix([point[k] - o[k] - x[2] * d[k] for k in range(3)])
            jacobian = mpmath.matrix([[ds[k], dt[k], -d[k]] for k in range(3)])
            try:
                step = mpmath.lu_solve(jacobian, residual)
            except ZeroDivisionError:  # singular: a pole or a grazing hit
                break
            x -= step
            if mpmath.norm(step) < _STEP_CONVERGED:
                converged = True
                break
        _, ds, dt = patch.point_and_derivatives(x[0], x[1])
        normal = np.array([float(ds[1] * dt[2] - ds[2] * dt[1]),
                           float(ds[2] * dt[0] - ds[0] * dt[2]),
                           float(ds[0] * dt[1] - ds[1] * dt[0])])
        length = np.linalg.norm(normal)
        return RefinedHit(float(x[2]), normal / length if length > 0 else normal, converged)


def check_hits(scene, origins: np.ndarray, direction: np.ndarray, hits, count: int,
               seed: int) -> Score:
    """Our hits (a `Hits` of rays o + t d, one direction) against mpmath's refinement
    of them, on `count` random hit rays."""
    patches = [(f, face, p) for f, face in enumerate(scene.faces) for p in face.patches]
    rays = np.flatnonzero(hits.hit)
    rng = np.random.default_rng(seed)
    rays = np.sort(rng.choice(rays, size=min(count, len(rays)), replace=False))
    t_ref, normal_ref = np.empty(len(rays)), np.empty((len(rays), 3))
    cache: dict[int, MpPatch] = {}
    for k, ray in enumerate(rays):
        f, face, patch = patches[hits.patch[ray]]
        if f != hits.face[ray]:
            raise RuntimeError("hits number patches otherwise than the scene's flattened order")
        mp = cache.setdefault(int(hits.patch[ray]), MpPatch(patch.control_points))
        s, t = patch.u_map.to_piece(hits.u[ray]), patch.v_map.to_piece(hits.v[ray])
        refined = refine(mp, origins[ray], direction, float(s), float(t),
                         float(hits.t[ray]))
        orientation = np.sign(patch.u_map.hi - patch.u_map.lo) * np.sign(patch.v_map.hi - patch.v_map.lo)
        t_ref[k] = refined.depth if refined.converged else np.nan
        normal_ref[k] = refined.normal * orientation * (-1.0 if face.reversed else 1.0)
    ok = np.isfinite(t_ref)
    reference = Probe(t_ref[ok], hits.face[rays][ok], normal_ref[ok])
    s = score(Probe(hits.t, hits.face, hits.normal).take(rays[ok]), reference, scene.diagonal())
    # A hit mpmath could not refine (a singular point) counts as a mismatch.
    return replace(s, mismatches=s.mismatches + int(np.count_nonzero(~ok)))
