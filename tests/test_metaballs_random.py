"""Metaball hits on 12,000 random rays over 250 random ball sets (1-8 balls, a quarter of
them negative; rays from outside, and a fifth starting somewhere along their chords)
against an independent oracle: the exact field sum sampled densely along each ray in
float64 (vectorised) brackets the first sign change, bisection refines it, and mpmath at
30 digits decides every disagreement and verifies every hit the kernel reports: the
exact field must change sign within DELTA of it. The oracle misses pairs of roots closer
than its sampling step; a kernel root earlier than the oracle's is therefore accepted
when mpmath confirms it."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

from illustrator.bench.metaball_field import field_along_ray, field_gradient
from illustrator.rays import METABALLS
from illustrator.scene import Metaballs, Scene

SETS, RAYS_PER_SET = 250, 48
SAMPLES = 2048          # oracle grid along each ray's span of chords
BISECTIONS = 60
DELTA = 1e-10           # verified bracket half-width, relative to 1 + |t|
AGREE = 1e-12           # kernel against the bisected oracle, relative to 1 + |t| (measured
                        # worst 3e-14: both are within rounding of the root)
TOUCH = 1e-12           # |field - T| at a touching hit, relative to 1 + sum |q|
NORMAL_TOL = 1e-8       # |n - n_exact|, where the field's gradient is not tiny
mpmath.mp.dps = 30


def wyvill(x):
    return np.where(x < 1.0, (1.0 - x) ** 2 * (1.0 - 4.0 * x / 9.0), 0.0)


def random_set(rng):
    k = int(rng.integers(1, 9))
    centers = rng.uniform(-1, 1, (k, 3))
    radii = rng.uniform(0.3, 1.5, k)
    densities = rng.uniform(0.5, 2.0, k) * np.where(rng.random(k) < 0.25, -1.0, 1.0)
    return Metaballs(centers, radii, densities, float(rng.uniform(0.2, 0.8)))


def chords(balls, o, d):
    """(rays, balls) entry and exit parameters, NaN where the ray misses the sphere."""
    m = o[:, None, :] - balls.centers[None]
    dd = np.einsum("ij,ij->i", d, d)[:, None]
    tc = -np.einsum("ikj,ij->ik", m, d) / dd
    p = m + tc[..., None] * d[:, None, :]
    h2 = balls.radii[None] ** 2 - np.einsum("ikj,ikj->ik", p, p)
    half = np.sqrt(np.where(h2 > 0, h2, np.nan) / dd)
    return tc - half, tc + half


def g_float(balls, o, d, t):
    """field - threshold at o + t d; t of shape (rays, samples)."""
    x = o[:, None, :] + t[..., None] * d[:, None, :]
    r2 = ((x[:, :, None, :] - balls.centers[None, None]) ** 2).sum(-1) / balls.radii ** 2
    return (balls.densities * wyvill(r2)).sum(-1) - balls.threshold


def oracle(balls, o, d, t_min):
    """First sign change of the sampled field after t_min, bisected (inf if none)."""
    enter, leave = chords(balls, o, d)
    lo = np.maximum(np.nanmin(np.where(np.isnan(enter), np.inf, enter), axis=1), t_min)
    hi = np.nanmax(np.where(np.isnan(leave), -np.inf, leave), axis=1)
    out = np.full(len(o), np.inf)
    live = np.flatnonzero(hi > lo)
    if not live.size:
        return out
    s = np.linspace(0, 1, SAMPLES)
    t = lo[live, None] + (hi - lo)[live, None] * s
    g = g_float(balls, o[live], d[live], t)
    change = (np.sign(g[:, :-1]) != np.sign(g[:, 1:])) & (g[:, 1:] != 0) | (g[:, 1:] == 0)
    has = change.any(axis=1)
    first = np.argmax(change, axis=1)
    rows = np.flatnonzero(has)
    a, b = t[rows, first[rows]], t[rows, first[rows] + 1]
    ga = g[rows, first[rows]]
    for _ in range(BISECTIONS):
        m = 0.5 * (a + b)
        gm = g_float(balls, o[live][rows], d[live][rows], m[:, None])[:, 0]
        left = np.sign(gm) != np.sign(ga)
        b = np.where(left, m, b)
        a = np.where(left, a, m)
        ga = np.where(left, ga, gm)
    out[live[rows]] = 0.5 * (a + b)
    return out


def crosses(balls, o, d, t, delta):
    """Does the exact field minus T change sign on [t - delta, t + delta]?"""
    before, after = field_along_ray(balls, o, d, t - delta), field_along_ray(balls, o, d, t + delta)
    return mpmath.sign(before) != mpmath.sign(after)


@pytest.fixture(scope="module")
def cases():
    rng = np.random.default_rng(20261212)
    out = []
    for _ in range(SETS):
        balls = random_set(rng)
        u = rng.standard_normal((RAYS_PER_SET, 3))
        o = 4.0 * u / np.linalg.norm(u, axis=1, keepdims=True)
        # Aimed near a ball's centre (most rays meet the surface), at random lengths.
        aim = balls.centers[rng.integers(0, len(balls.radii), RAYS_PER_SET)]
        aim = aim + rng.normal(0, 0.4, (RAYS_PER_SET, 3))
        d = (aim - o) * rng.uniform(0.5, 2.0, (RAYS_PER_SET, 1))
        t_min = np.where(rng.random(RAYS_PER_SET) < 0.2, rng.uniform(0.5, 1.5, RAYS_PER_SET)
                         / np.linalg.norm(d, axis=1) * 4.0, 0.0)
        scene = Scene(metaballs=balls)
        hits = scene.intersect(o, d, t_min)
        out.append((balls, o, d, t_min, hits, oracle(balls, o, d, t_min)))
    return out


def test_against_the_oracle(cases):
    rays = hits_total = tangents = 0
    worst = 0.0
    failures = []
    for balls, o, d, t_min, hits, t_oracle in cases:
        for i in range(len(o)):
            rays += 1
            tk, to = hits.t[i], t_oracle[i]
            delta = DELTA * (1 + abs(tk if np.isfinite(tk) else to))
            if np.isfinite(tk):
                hits_total += 1
                assert hits.face[i] == METABALLS and hits.patch[i] == -1 and hits.body[i] == 0
                assert tk > t_min[i]
                if not crosses(balls, o[i], d[i], tk, delta):
                    # A touching ray: allowed if the exact field is at T there to rounding.
                    scale = 1 + np.abs(balls.densities).sum()
                    if abs(field_along_ray(balls, o[i], d[i], tk)) > TOUCH * scale:
                        failures.append(f"no root at kernel t = {tk!r} (oracle {to!r})")
                    tangents += 1
                    continue
                if np.isfinite(to):
                    if to < tk - delta and crosses(balls, o[i], d[i], to, delta):
                        failures.append(f"kernel t = {tk!r} skips the root at {to!r}")
                    elif abs(to - tk) <= 1e-6:
                        worst = max(worst, abs(to - tk) / (1 + abs(to)))
            elif np.isfinite(to) and crosses(balls, o[i], d[i], to, delta):
                failures.append(f"kernel misses the root at {to!r}")
    assert rays >= 10_000 and hits_total >= 5_000
    assert not failures, f"{len(failures)} of {rays} rays: " + "; ".join(failures[:5])
    assert tangents <= rays // 1000, f"{tangents} touching hits"
    assert worst <= AGREE, worst


def test_normals(cases):
    """Unit outward normals: minus the normalised gradient of the exact field."""
    checked = 0
    for balls, o, d, _, hits, _ in cases:
        for i in np.flatnonzero(hits.hit):
            grad = field_gradient(balls, o[i] + hits.t[i] * d[i])
            norm = np.linalg.norm(grad)
            if norm < 1e-3:
                continue  # near a saddle of the field the normal is ill-conditioned
            assert np.linalg.norm(hits.normal[i] + grad / norm) <= NORMAL_TOL, \
                (hits.normal[i], -grad / norm)
            checked += 1
    assert checked >= 5_000
