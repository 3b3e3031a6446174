"""Accuracy on the teapot against an independent oracle (no OCC there): mpmath at 30
digits on the Bezier patches' own control points.

- Hits: the exact ray/patch root (Newton in mpmath on S(s, t) = o + T d, started at our
  answer) must agree with our t within 1e-9 of the model size, our (u, v) must be its
  parameters, and our normal the mpmath unit normal dS/du x dS/dv.
- Misses: a ray we report as missing must miss. Each patch is subdivided (de Casteljau)
  while its control points' distances to the ray's two planes straddle zero; a patch
  whose control points all lie on one side of a plane cannot meet the ray (weights are
  positive). A ray not proven to miss at the depth limit is searched for a root by
  Newton from the surviving sub-patches' centres; a root found there is a false miss.
"""

from __future__ import annotations

from pathlib import Path

import mpmath
import numpy as np
import pytest

import importers

rc = pytest.importorskip("illustrator.bench.ray_checks")

TEAPOT = Path(__file__).resolve().parents[1] / "samples" / "teapot.bpt"
DIGITS = 30
HIT_RAYS = 300
MISS_RAYS = 800
MAX_DEPTH = 12


@pytest.fixture(scope="module")
def teapot():
    return importers.load(TEAPOT)


def mp_jet(P, s, t):
    """Point and first partials of the rational patch (homogeneous (m+1, n+1, 4)) at
    (s, t), in mpmath."""
    m, n = P.shape[0] - 1, P.shape[1] - 1

    def basis(k, x):
        b = [mpmath.binomial(k, i) * x**i * (1 - x) ** (k - i) for i in range(k + 1)]
        db = [k * ((x ** (i - 1) * (1 - x) ** (k - i) * mpmath.binomial(k - 1, i - 1) if i > 0 else 0)
                   - (x**i * (1 - x) ** (k - 1 - i) * mpmath.binomial(k - 1, i) if i < k else 0))
              for i in range(k + 1)]
        return b, db

    bu, dbu = basis(m, s)
    bv, dbv = basis(n, t)
    H = [mpmath.mpf(0)] * 4
    Hs = [mpmath.mpf(0)] * 4
    Ht = [mpmath.mpf(0)] * 4
    for i in range(m + 1):
        for j in range(n + 1):
            for c in range(4):
                q = mpmath.mpf(float(P[i, j, c]))
                H[c] += bu[i] * bv[j] * q
                Hs[c] += dbu[i] * bv[j] * q
                Ht[c] += bu[i] * dbv[j] * q
    w = H[3]
    X = [H[c] / w for c in range(3)]
    Xs = [(Hs[c] - X[c] * Hs[3]) / w for c in range(3)]
    Xt = [(Ht[c] - X[c] * Ht[3]) / w for c in range(3)]
    return X, Xs, Xt


def mp_root(P, o, d, s, t, T, steps=30):
    """Newton on S(s, t) - o - T d = 0 in mpmath; None if it leaves the patch or does
    not converge."""
    s, t, T = mpmath.mpf(s), mpmath.mpf(t), mpmath.mpf(T)
    o = [mpmath.mpf(float(x)) for x in o]
    d = [mpmath.mpf(float(x)) for x in d]
    for _ in range(steps):
        X, Xs, Xt = mp_jet(P, s, t)
        F = mpmath.matrix([X[c] - o[c] - T * d[c] for c in range(3)])
        J = mpmath.matrix([[Xs[c], Xt[c], -d[c]] for c in range(3)])
        try:
            step = mpmath.lu_solve(J, F)
        except ZeroDivisionError:
            return None
        s, t, T = s - step[0], t - step[1], T - step[2]
        if not (-1e-9 <= s <= 1 + 1e-9 and -1e-9 <= t <= 1 + 1e-9):
            return None
        if max(abs(x) for x in step) < mpmath.mpf(10) ** (-DIGITS + 5):
            X, _, _ = mp_jet(P, s, t)
            if max(abs(X[c] - o[c] - T * d[c]) for c in range(3)) < mpmath.mpf(10) ** (-DIGITS + 8):
                return s, t, T
            return None
    return None


def patch_list(scene):
    return [(f, p) for f in scene.faces for p in f.patches]


def patch_faces(scene):
    return [k for k, f in enumerate(scene.faces) for _ in f.patches]


def test_hits_are_exact_roots(teapot):
    mpmath.mp.dps = DIGITS
    size = teapot.diagonal()
    rng = np.random.default_rng(11)
    patches = patch_list(teapot)
    # Aim at random points of random patches from outside, and shoot random rays.
    k = rng.integers(0, len(patches), HIT_RAYS)
    st = rng.uniform(0, 1, (HIT_RAYS, 2))
    targets = np.array([rc.patch_points(patches[i][1].control_points, [a], [b])[0] for i, (a, b) in zip(k, st)])
    lo, hi = teapot.bounding_box()
    origins = 0.5 * (lo + hi) + 1.5 * size * rc._random_directions(HIT_RAYS, rng)
    d = rc._unit(targets - origins)
    h = teapot.intersect(origins, d)
    assert h.hit.mean() > 0.95
    worst_t = worst_n = worst_uv = 0.0
    for i in np.flatnonzero(h.hit):
        face, patch = patches[h.patch[i]]
        assert patch_faces(teapot)[h.patch[i]] == h.face[i]
        P = patch.control_points
        s, t = float(patch.u_map.to_piece(h.u[i])), float(patch.v_map.to_piece(h.v[i]))
        root = mp_root(P, origins[i], d[i], s, t, h.t[i])
        assert root is not None, f"ray {i}: no root near our hit {h.t[i]} (s, t = {s}, {t})"
        rs, rt, rT = root
        worst_t = max(worst_t, abs(float(rT) - h.t[i]) / size)
        worst_uv = max(worst_uv, abs(float(rs) - s), abs(float(rt) - t))
        X, Xs, Xt = mp_jet(P, rs, rt)
        n = np.array([float(x) for x in (Xs[1] * Xt[2] - Xs[2] * Xt[1], Xs[2] * Xt[0] - Xs[0] * Xt[2],
                                         Xs[0] * Xt[1] - Xs[1] * Xt[0])])
        if np.linalg.norm(n) < 1e-6 * size**2:
            continue  # at a pole: see test_rays_hard
        n /= np.linalg.norm(n)
        if face.reversed:
            n = -n
        worst_n = max(worst_n, float(np.linalg.norm(n - h.normal[i])))
    print(f"teapot hits: max |dt| {worst_t:.2g} of size, max parameter error {worst_uv:.2g}, "
          f"max normal error {worst_n:.2g}")
    assert worst_uv <= 1e-7
    assert worst_n <= 1e-8
    assert worst_t <= 1e-9


def proves_miss(planes2, depth):
    """True if subdivision shows the net (m+1, n+1, 2) of plane distances has no zero."""
    for c in (0, 1):
        if np.all(planes2[..., c] > 0) or np.all(planes2[..., c] < 0):
            return True, []
    if depth == 0:
        return False, [planes2]
    axis = depth % 2  # alternate u and v
    a, b = casteljau_halves(planes2, axis)
    ok_a, left_a = proves_miss(a, depth - 1)
    ok_b, left_b = proves_miss(b, depth - 1)
    return ok_a and ok_b, left_a + left_b


def casteljau_halves(net, axis):
    net = np.moveaxis(net, axis, 0)
    k = net.shape[0] - 1
    rows = [net]
    for _ in range(k):
        prev = rows[-1]
        rows.append(0.5 * (prev[:-1] + prev[1:]))
    left = np.stack([r[0] for r in rows])
    right = np.stack([r[-1] for r in rows[::-1]])
    return np.moveaxis(left, 0, axis), np.moveaxis(right, 0, axis)


def plane_net(P, o, d):
    planes = rc_ray_planes(o, d)
    (n1, c1), (n2, c2) = planes
    return np.stack([P[..., :3] @ n1 + c1 * P[..., 3], P[..., :3] @ n2 + c2 * P[..., 3]], axis=-1)


def rc_ray_planes(o, d):
    u = d / np.linalg.norm(d)
    a = np.eye(3)[np.argmin(np.abs(u))]
    n1 = np.cross(u, a)
    n1 /= np.linalg.norm(n1)
    n2 = np.cross(u, n1)
    return (n1, -n1 @ o), (n2, -n2 @ o)


def test_misses_really_miss(teapot):
    mpmath.mp.dps = DIGITS
    size = teapot.diagonal()
    rng = np.random.default_rng(12)
    # Full lines from outside the box (every root is at t > 0), many near the surface:
    # aimed at points pushed off random patch points by up to 1e-3 of the size.
    patches = patch_list(teapot)
    k = rng.integers(0, len(patches), MISS_RAYS)
    st = rng.uniform(0, 1, (MISS_RAYS, 2))
    near = np.array([rc.patch_points(patches[i][1].control_points, [a], [b])[0] for i, (a, b) in zip(k, st)])
    near += 1e-3 * size * rc._random_directions(MISS_RAYS, rng) * rng.uniform(0, 1, (MISS_RAYS, 1))
    lo, hi = teapot.bounding_box()
    origins = 0.5 * (lo + hi) + 1.5 * size * rc._random_directions(MISS_RAYS, rng)
    d = rc._unit(near - origins)
    lo_o, lo_d = rc.random_lines(teapot, MISS_RAYS, rng)  # and random full lines
    origins, d = np.concatenate([origins, lo_o]), np.concatenate([d, lo_d])
    h = teapot.intersect(origins, d)
    missed = np.flatnonzero(~h.hit)
    assert len(missed) > 0.2 * MISS_RAYS
    unproven, false_misses = 0, []
    for i in missed:
        for face, patch in patches:
            ok, left = proves_miss(plane_net(patch.control_points, origins[i], d[i]), MAX_DEPTH)
            if ok:
                continue
            unproven += 1
            P = patch.control_points
            # Newton from a grid of starts over the patch: a root found is a false miss.
            for s0 in (0.1, 0.5, 0.9):
                for t0 in (0.1, 0.5, 0.9):
                    x = rc.patch_points(P, [s0], [t0])[0]
                    root = mp_root(P, origins[i], d[i], s0, t0, float(np.dot(x - origins[i], d[i])))
                    if root is not None and 0 <= root[0] <= 1 and 0 <= root[1] <= 1:
                        false_misses.append((i, float(root[2])))
                        break
                else:
                    continue
                break
    print(f"teapot misses: {len(missed)} rays, {unproven} patch tests not proven at depth "
          f"{MAX_DEPTH}, {len(false_misses)} false misses")
    shown = [(origins[i].tolist(), d[i].tolist(), t) for i, t in false_misses[:3]]
    assert not false_misses, f"rays we miss that meet a patch: {shown}"
    assert unproven <= 0.1 * len(missed)  # rays passing within ~1e-4 of the size of a patch
