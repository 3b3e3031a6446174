"""Writes rays_hard.json: hard rays for scene.intersect with their answers in closed form
(or, for the teapot's patch seam, by mpmath on the seam curve's own control points).

Solids (built by tests/test_rays_hard.py): "sphere" radius 10 at the origin (CadQuery;
poles at z = +-10, patch seams on the meridians every 90 degrees), "cylinder" radius 5,
z in [-10, 10] with caps, "box" 20 x 14 x 10 centred, "filleted_box" that box with all edges filleted at radius 2
(the points within 2 of the box [-8, 8] x [-5, 5] x [-3, 3]; its corners are sphere
patches with a pole each, e.g. at (-8, -5, -5) and (-8, 7, 3)), "teapot"
samples/teapot.bpt.

Each case: solid, origin, direction, t_min, and `expect`:
  {"hits": [t...], "normals": [[n...] allowed per hit] or null}  the walk's hits in order
  {"miss": true}                                                   a clean miss
  {"hit_or_miss": t, "t_tol": r}       tangent: a miss, or a hit within r * size of t
  {"within_or_miss": [lo, hi]}         degenerate contact along a segment
Tolerances are relative to the model size; "t_tol" defaults to 1e-9.
Run: python tests/data/make_rays_hard.py
"""

import json
import math
from pathlib import Path

import mpmath
import numpy as np

R_SPHERE, R_CYL = 10.0, 5.0
cases = []


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def add(name, solid, origin, direction, expect, t_min=0.0, note=""):
    cases.append(dict(name=name, solid=solid, origin=[float(x) for x in origin],
                      direction=[float(x) for x in direction], t_min=float(t_min),
                      expect=expect, note=note))


def deg(a):
    return math.radians(a)


# --- grazing: tangent rays, just inside, just outside ------------------------------------
p = R_SPHERE * np.array([math.cos(deg(20)) * math.cos(deg(30)), math.cos(deg(20)) * math.sin(deg(30)),
                         math.sin(deg(20))])
d = unit(np.cross(p, [0.3, -0.2, 1.0]))
add("sphere tangent", "sphere", p - 30 * d, d, {"hit_or_miss": 30.0, "t_tol": 1e-6},
    note="touches at one point: a hit there or a clean miss")
for delta, label in [(1e-6, "just inside"), (-1e-6, "just outside")]:
    q = p * (1 - delta)  # the line moves toward the centre by delta * R
    h = math.sqrt(max(R_SPHERE**2 - np.dot(q, q), 0.0))
    expect = {"hits": [30.0 - h, 30.0 + h], "normals": None} if delta > 0 else {"miss": True}
    add(f"sphere tangent {label} by 1e-6 R", "sphere", q - 30 * d, d, expect)
phi = deg(37)
p = np.array([R_CYL * math.cos(phi), R_CYL * math.sin(phi), -4.0])
d = np.array([-math.sin(phi), math.cos(phi), 0.0])
add("cylinder tangent", "cylinder", p - 30 * d, d, {"hit_or_miss": 30.0, "t_tol": 1e-6})
for delta, label in [(1e-6, "just inside"), (-1e-6, "just outside")]:
    q = p * np.array([1 - delta, 1 - delta, 1])
    h = math.sqrt(max(R_CYL**2 - q[0] ** 2 - q[1] ** 2, 0.0))
    expect = {"hits": [30.0 - h, 30.0 + h], "normals": None} if delta > 0 else {"miss": True}
    add(f"cylinder tangent {label} by 1e-6 R", "cylinder", q - 30 * d, d, expect)
add("cylinder tangent along a ruling", "cylinder", [-30, 5, 3], [1, 0, 0], {"hit_or_miss": 30.0, "t_tol": 1e-6})
add("cylinder: ray lying on the surface along its seam", "cylinder", [5, 0, -30], [0, 0, 1],
    {"within_or_miss": [20.0, 40.0]}, note="the ray lies in the side face from the rim on")

# --- poles -------------------------------------------------------------------------------
add("sphere: down the axis through both poles", "sphere", [0, 0, 30], [0, 0, -1],
    {"hits": [20.0, 40.0], "normals": [[[0, 0, 1]], [[0, 0, -1]]]})
north = np.array([0, 0, R_SPHERE])
q = R_SPHERE * np.array([math.sin(deg(60)) * math.cos(deg(45)), math.sin(deg(60)) * math.sin(deg(45)),
                         math.cos(deg(60))])
chord = float(np.linalg.norm(north - q))
d = unit(north - q)
add("sphere: oblique line into one patch, out through its pole", "sphere", q - 30 * d, d,
    {"hits": [30.0, 30.0 + chord], "normals": None})
add("sphere: oblique line in through a pole, out through the same patch", "sphere", north - 30 * (-d), -d,
    {"hits": [30.0, 30.0 + chord], "normals": None})
# Two lines found by the leak tests (through the north pole in random directions).
for label, o, d in [
        ("in elsewhere, out through the pole",
         [65.80993166445458, 21.64678423959985, 9.314707066992582],
         [-0.9498845440455932, -0.312444417695568, 0.009891351483639505]),
        ("in through the pole, out elsewhere",
         [56.76525895021283, 39.55142006414697, 13.65930966504285],
         [-0.8193359383881047, -0.5708755755216803, -0.05281758550401722])]:
    o, d = np.array(o), np.array(d)  # d is a unit vector to double precision
    b, c = float(np.dot(o, d)), float(np.dot(o, o)) - R_SPHERE**2
    mpmath.mp.dps = 40
    B = sum(mpmath.mpf(x) * mpmath.mpf(y) for x, y in zip(o, d))
    DD = sum(mpmath.mpf(y) ** 2 for y in d)
    C = sum(mpmath.mpf(x) ** 2 for x in o) - R_SPHERE**2
    root = mpmath.sqrt(B * B - DD * C)
    add(f"sphere: random line {label}", "sphere", o, d,
        {"hits": [float((-B - root) / DD), float((-B + root) / DD)], "normals": None})

add("teapot: lid pole from above", "teapot", [0, 0, 10], [0, 0, -1],
    {"hits": [6.85], "normals": [[[0, 0, 1], [0, 0, -1]]], "first_only": True},
    note="the lid's knob is flat at its pole: the normal is vertical")
d = unit([0.3, 0.2, -1.0])
add("teapot: oblique ray through the lid pole", "teapot", np.array([0, 0, 3.15]) - 10 * d, d,
    {"hits": [10.0], "normals": [[[0, 0, 1], [0, 0, -1]]], "first_only": True})
add("teapot: bottom pole from below", "teapot", [0, 0, -10], [0, 0, 1],
    {"hits": [10.0], "normals": [[[0, 0, 1], [0, 0, -1]]], "first_only": True})

# Lines through a pole at shallow angles to the tangent plane there, from several
# azimuths (on and between the patch seams): the pole and the line's other crossing of
# the same patch, close to it, must both be found.
def sphere_line_hits(o, d):
    """Both crossings of the line o + t d with the sphere, in 40 digits."""
    mpmath.mp.dps = 40
    B = sum(mpmath.mpf(x) * mpmath.mpf(y) for x, y in zip(o, d))
    DD = sum(mpmath.mpf(y) ** 2 for y in d)
    C = sum(mpmath.mpf(x) ** 2 for x in o) - R_SPHERE**2
    root = mpmath.sqrt(B * B - DD * C)
    return [float((-B - root) / DD), float((-B + root) / DD)]


def sphere_normals(o, d, ts):
    return [[[float(x) for x in (np.asarray(o) + t * np.asarray(d)) / R_SPHERE]] for t in ts]


for pole in (1, -1):
    for elevation in (0.3, 1e-2, 1e-3, 1e-4):
        for azimuth in (0.0, 17.0, 45.0, 90.0, 200.0):
            a, e = deg(azimuth), elevation
            for sense, label in ((-1, "in through"), (1, "out through")):
                # Into the sphere at the pole means moving away from the pole's side.
                d = unit([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), sense * pole * math.sin(e)])
                o = np.array([0.0, 0.0, pole * R_SPHERE]) - 30 * d
                ts = sphere_line_hits(o, d)
                where = "north" if pole > 0 else "south"
                add(f"sphere: {label} the {where} pole, elevation {elevation:g}, azimuth {azimuth:g}",
                    "sphere", o, d, {"hits": ts, "normals": sphere_normals(o, d, ts)})


FILLET_CORE = ((-8, 8), (-5, 5), (-3, 3))
FILLET_R = 2


def filleted_box_hits(o, d):
    """Both crossings of the line with the filleted box: the roots of the distance to
    its core box minus the radius, a convex function along the line (40 digits)."""
    mpmath.mp.dps = 40
    O = [mpmath.mpf(x) for x in o]
    D = [mpmath.mpf(x) for x in d]

    def g(t):
        s = 0
        for k, (lo, hi) in enumerate(FILLET_CORE):
            x = O[k] + t * D[k]
            s += (lo - x) ** 2 if x < lo else (x - hi) ** 2 if x > hi else 0
        return mpmath.sqrt(s) - FILLET_R

    a, b = mpmath.mpf(-200), mpmath.mpf(200)
    for _ in range(400):  # golden section on the convex g
        c, e = a + (b - a) * 0.382, a + (b - a) * 0.618
        if g(c) <= g(e):
            b = e
        else:
            a = c
    low = a
    assert g(low) < 0

    def crossing(inside, outside):
        for _ in range(200):
            mid = (inside + outside) / 2
            inside, outside = (mid, outside) if g(mid) < 0 else (inside, mid)
        return float((inside + outside) / 2)

    return [crossing(low, mpmath.mpf(-200)), crossing(low, mpmath.mpf(200))]


# (pole, its outward normal, the two tangent directions there)
for pole, normal, tangents in (((-8, -5, -5), (0, 0, -1), ((1, 0, 0), (0, 1, 0))),
                               ((-8, 7, 3), (0, 1, 0), ((1, 0, 0), (0, 0, 1)))):
    for elevation in (0.3, 1e-3):
        for azimuth in (0.0, 45.0, 225.0, 300.0):
            a = deg(azimuth)
            along = math.cos(a) * np.array(tangents[0]) + math.sin(a) * np.array(tangents[1])
            for sense, label in ((-1, "in through"), (1, "out through")):
                d = unit(math.cos(elevation) * along + sense * math.sin(elevation) * np.array(normal, float))
                o = np.array(pole, float) - 30 * d
                add(f"filleted box: {label} the corner pole {pole}, elevation {elevation:g}, "
                    f"azimuth {azimuth:g}", "filleted_box", o, d,
                    {"hits": filleted_box_hits(o, d), "normals": None})


def teapot_patch_hit(o, d, faces, away_from, min_gap, after):
    """The line's crossing after t = `after` with the faces' bicubic patches, at least
    min_gap from `away_from` (the lines here cross them there once): the grid point
    nearest to the line, polished by mpmath on X(u, v) = o + t d."""
    from importers.bpt import read_bpt

    mpmath.mp.dps = 40
    scene = read_bpt(Path(__file__).resolve().parents[2] / "samples" / "teapot.bpt")
    grid = np.linspace(0, 1, 401)
    best = None
    for f in faces:
        P = scene.faces[f].patches[0].control_points
        B = np.array([[math.comb(3, i) * s**i * (1 - s) ** (3 - i) for i in range(4)] for s in grid])
        X = np.einsum("ai,bj,ijk->abk", B, B, P)
        X = X[..., :3] / X[..., 3:]
        rel = X - o
        t = rel @ d
        dist = np.linalg.norm(rel - t[..., None] * d, axis=-1)
        dist[(t <= after) | (np.linalg.norm(X - away_from, axis=-1) < min_gap)] = np.inf
        k = np.unravel_index(np.argmin(dist), dist.shape)
        if best is None or dist[k] < best[0]:
            best = (dist[k], f, grid[k[0]], grid[k[1]], t[k])
    _, f, u0, v0, t0 = best
    P = scene.faces[f].patches[0].control_points
    # Zoom in on the crossing in floats, so that Newton starts in its basin (the pole
    # nearby is a root too).
    span = 2 * (grid[1] - grid[0])
    for _ in range(12):
        us = np.clip(np.linspace(u0 - span, u0 + span, 41), 0, 1)
        vs = np.clip(np.linspace(v0 - span, v0 + span, 41), 0, 1)
        Bu = np.array([[math.comb(3, i) * s**i * (1 - s) ** (3 - i) for i in range(4)] for s in us])
        Bv = np.array([[math.comb(3, i) * s**i * (1 - s) ** (3 - i) for i in range(4)] for s in vs])
        X = np.einsum("ai,bj,ijk->abk", Bu, Bv, P)
        X = X[..., :3] / X[..., 3:]
        rel = X - o
        t = rel @ d
        dist = np.linalg.norm(rel - t[..., None] * d, axis=-1)
        dist[(t <= after) | (np.linalg.norm(X - away_from, axis=-1) < min_gap)] = np.inf
        k = np.unravel_index(np.argmin(dist), dist.shape)
        u0, v0, t0 = us[k[0]], vs[k[1]], t[k]
        span /= 4

    def X(u, v):
        h = [sum(mpmath.binomial(3, i) * u**i * (1 - u) ** (3 - i) * mpmath.binomial(3, j) * v**j
                 * (1 - v) ** (3 - j) * mpmath.mpf(P[i, j, c]) for i in range(4) for j in range(4))
             for c in range(4)]
        return [h[c] / h[3] for c in range(3)]

    def eqs(u, v, t):
        x = X(u, v)
        return [x[c] - (mpmath.mpf(o[c]) + t * mpmath.mpf(d[c])) for c in range(3)]

    u, v, t = mpmath.findroot(eqs, (u0, v0, t0), verify=False)
    residual = max(abs(r) for r in eqs(u, v, t))
    assert 0 <= u <= 1 and 0 <= v <= 1 and residual < 1e-30, (f, u, v, t, residual)
    return float(t)


LID_POLE = np.array([0.0, 0.0, 3.15])
for slope in (0.3, 0.05, 0.003):
    for azimuth in (0.0, 30.0, 45.0, 200.0, 271.0):
        a = deg(azimuth)
        d = unit([math.cos(a), math.sin(a), -slope])
        o = LID_POLE - 10 * d
        exit_t = teapot_patch_hit(o, d, range(20, 28), LID_POLE, min(3 * slope, 0.1), 10.0)
        add(f"teapot: shallow line in through the lid pole, slope {slope:g}, azimuth {azimuth:g}",
            "teapot", o, d, {"hits": [10.0, exit_t], "normals": None, "first_only": True},
            note="enters the knob at its pole and leaves it close by")
for azimuth in (10.0, 135.0):
    a = deg(azimuth)
    d = unit([math.cos(a), math.sin(a), 0.01])
    add(f"teapot: shallow ray up through the bottom pole, azimuth {azimuth:g}", "teapot",
        -10 * d, d, {"hits": [10.0], "normals": [[[0, 0, 1], [0, 0, -1]]], "first_only": True})

# --- along patch boundaries ------------------------------------------------------------------
add("cylinder: ray in the plane of two seams (hits both)", "cylinder", [-30, 0, 2], [1, 0, 0],
    {"hits": [25.0, 35.0], "normals": [[[-1, 0, 0]], [[1, 0, 0]]]})
add("sphere: ray in the plane of two meridian seams", "sphere", [-30, 0, 3], [1, 0, 0],
    {"hits": [30 - math.sqrt(91), 30 + math.sqrt(91)], "normals": None})


def teapot_seam_t(z0):
    """Where the ray (0, -10, z0) + t (0, 1, 0) meets the teapot body's seam in x = 0,
    y < 0 (clear of the handle and the spout): solve z(s) = z0 on each body boundary
    curve lying in that plane (mpmath)."""
    from importers.bpt import read_bpt

    mpmath.mp.dps = 40
    scene = read_bpt(Path(__file__).resolve().parents[2] / "samples" / "teapot.bpt")
    best = None
    for f in scene.faces[:12]:  # rim and body
        for p in f.patches:
            P = p.control_points[..., :3] / p.control_points[..., 3:]
            for row in (P[:, 0], P[:, -1], P[0], P[-1]):
                if np.all(row[:, 0] == 0) and np.all(row[:, 1] < 0):
                    def curve(s, k):
                        n = len(row) - 1
                        return sum(mpmath.binomial(n, i) * s**i * (1 - s) ** (n - i) * mpmath.mpf(row[i][k])
                                   for i in range(n + 1))
                    zs = row[:, 2]
                    if min(zs) <= z0 <= max(zs):
                        for s0 in np.linspace(0.05, 0.95, 10):
                            try:
                                s = mpmath.findroot(lambda s: curve(s, 2) - z0, s0)
                            except (ValueError, ZeroDivisionError):
                                continue
                            if 0 <= s <= 1:
                                t = float(curve(s, 1) + 10)
                                best = t if best is None else min(best, t)
    return best


t_seam = teapot_seam_t(1.0)
add("teapot: ray in the plane of the body's seam, hitting it", "teapot", [0, -10, 1.0], [0, 1, 0],
    {"hits": [t_seam], "normals": None, "first_only": True})

# --- shared edges and vertices of a box; planes --------------------------------------------
d = unit([1, 0, -1])
add("box: ray through the shared edge of top and -x", "box", np.array([-10, 0, 5]) - 30 * d, d,
    {"hits": [30.0, 30.0 + 10 * math.sqrt(2)], "normals": [[[0, 0, 1], [-1, 0, 0]], [[0, 0, -1]]]})
d = unit([1, 1, -1])
add("box: ray through a vertex", "box", np.array([-10, -7, 5]) - 30 * d, d,
    {"hits": [30.0, 30.0 + 10 * math.sqrt(3)],
     "normals": [[[0, 0, 1], [-1, 0, 0], [0, -1, 0]], [[0, 0, -1]]]})
add("box: ray in the plane of the top face", "box", [-30, 0, 5], [1, 0, 0], {"within_or_miss": [20.0, 40.0]},
    note="the ray runs along the top face from its edge at x = -10 to x = 10")
add("box: ray parallel to the top face, 1e-6 above it", "box", [-30, 0, 5 + 1e-6], [1, 0, 0], {"miss": True})
add("box: ray parallel to the top face, 1e-6 below it", "box", [-30, 0, 5 - 1e-6], [1, 0, 0],
    {"hits": [20.0, 40.0], "normals": [[[-1, 0, 0]], [[1, 0, 0]]]})

# --- starting on the surface ------------------------------------------------------------------
SIZE_BOX = math.sqrt(20**2 + 14**2 + 10**2)
add("box: start on a face going in", "box", [-10, 1, 2], [1, 0, 0], {"hits": [20.0], "normals": [[[1, 0, 0]]]},
    t_min=1e-9 * SIZE_BOX)
add("box: start on a face going out", "box", [-10, 1, 2], [-1, 0, 0], {"miss": True}, t_min=1e-9 * SIZE_BOX)
p = R_SPHERE * unit([0.3, 0.5, 0.6])
d = unit([-0.7, 0.1, -0.2])
add("sphere: start on the surface going in", "sphere", p, d, {"hits": [float(-2 * np.dot(p, d))], "normals": None},
    t_min=1e-9 * 20 * math.sqrt(3))

Path(__file__).with_name("rays_hard.json").write_text(json.dumps(cases, indent=1) + "\n")
print(f"{len(cases)} cases")
