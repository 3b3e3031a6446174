"""Writes metaballs_hard.json: hard rays for the metaball kernel with their answers, in
closed form where there is one (one ball, coincident balls: the iso-surface is a sphere
whose radius solves Wyvill's cubic), otherwise by mpmath at 40 digits on the exact field
sum along the ray (every root bracketed on a dense grid, then bisected).

Each case: balls (centers, radii, densities), threshold, origin, direction, t_min, and
`expect`:
  {"hits": [t...], "normals": [n per hit] or null}   the walk's hits in order
  {"miss": true}                                         a clean miss
  {"hit_or_miss": [t...], "t_tol": r}   tangent: a miss, or hits within r * size of
                                       the touching points
Tolerances are relative to the size of the balls' box; "t_tol" defaults to 1e-9.
Run: python tests/data/make_metaballs_hard.py
"""

import json
import math
from pathlib import Path

import mpmath

mpmath.mp.dps = 40
GRID = 20000  # bracketing samples per ray (the generator may take its time)
cases = []


def wyvill(x):
    return (1 - x) ** 2 * (1 - mpmath.mpf(4) * x / 9)


def iso_x(level):
    """x = r^2 / R^2 in [0, 1] where Wyvill's C(x) = level (0 < level < 1): C falls from
    1 to 0 on [0, 1], so the root is unique there."""
    return mpmath.findroot(lambda x: wyvill(x) - level, (0, 1), solver="anderson")


def field(balls, p):
    f = mpmath.mpf(0)
    for c, r, q in balls:
        x = sum((mpmath.mpf(p[k]) - c[k]) ** 2 for k in range(3)) / mpmath.mpf(r) ** 2
        if x < 1:
            f += q * wyvill(x)
    return f


def gradient(balls, p):
    g = [mpmath.mpf(0)] * 3
    for c, r, q in balls:
        m = [mpmath.mpf(p[k]) - c[k] for k in range(3)]
        x = sum(v * v for v in m) / mpmath.mpf(r) ** 2
        if x < 1:
            slope = -(1 - x) * (22 - 12 * x) / 9
            g = [g[k] + q * slope * 2 * m[k] / mpmath.mpf(r) ** 2 for k in range(3)]
    return g


def exact_roots(balls, threshold, origin, direction, t_min):
    """Every crossing of field = threshold after t_min, by bracketing on a grid over the
    chords and bisection; plus their outward normals."""
    o = [mpmath.mpf(v) for v in origin]
    d = [mpmath.mpf(v) for v in direction]
    dd = sum(v * v for v in d)
    chords = []  # (enter, leave, ball): only balls whose chord holds t add to the field
    for c, r, q in balls:
        m = [o[k] - c[k] for k in range(3)]
        tc = -sum(m[k] * d[k] for k in range(3)) / dd
        p2 = sum((m[k] + tc * d[k]) ** 2 for k in range(3))
        if p2 < mpmath.mpf(r) ** 2:
            half = mpmath.sqrt((mpmath.mpf(r) ** 2 - p2) / dd)
            chords.append((tc - half, tc + half, (c, r, q)))
    if not chords:
        return [], []
    lo = max(min(c[0] for c in chords), mpmath.mpf(t_min))
    hi = max(c[1] for c in chords)

    def g(t):
        near = [b for a, z, b in chords if a <= t <= z]
        return field(near, [o[k] + t * d[k] for k in range(3)]) - threshold
    ts = [lo + (hi - lo) * k / GRID for k in range(GRID + 1)]
    vals = [g(t) for t in ts]
    roots = []
    for a, b, fa, fb in zip(ts, ts[1:], vals, vals[1:]):
        if fa == 0 and a > t_min:
            roots.append(a)
        elif fa * fb < 0:
            roots.append(mpmath.findroot(g, (a, b), solver="anderson"))
    normals = []
    for t in roots:
        gr = gradient([b for _, _, b in chords], [o[k] + t * d[k] for k in range(3)])
        n = mpmath.sqrt(sum(v * v for v in gr))
        normals.append([float(-v / n) for v in gr])
    return [float(t) for t in roots], normals


def add(name, balls, threshold, origin, direction, expect=None, t_min=0.0, note=""):
    if expect is None:
        hits, normals = exact_roots(balls, threshold, origin, direction, t_min)
        expect = {"hits": hits, "normals": normals} if hits else {"miss": True}
    cases.append(dict(
        name=name, centers=[[float(v) for v in c] for c, _, _ in balls],
        radii=[float(r) for _, r, _ in balls], densities=[float(q) for _, _, q in balls],
        threshold=float(threshold), origin=[float(v) for v in origin],
        direction=[float(v) for v in direction], t_min=float(t_min), expect=expect, note=note))


X = [1.0, 0.0, 0.0]
T = mpmath.mpf("0.5")

# --- one ball, coincident balls: closed-form spheres --------------------------------------
rho1 = math.sqrt(iso_x(T))  # C(x) = T / q with q = 1: x = 1/4 exactly
add("one ball through the centre", [([0, 0, 0], 1.0, 1.0)], T, [-3, 0, 0], X,
    {"hits": [3 - rho1, 3 + rho1], "normals": [[-1, 0, 0], [1, 0, 0]]})
rho2 = math.sqrt(iso_x(T / 2))
add("two balls with the same centre", [([0, 0, 0], 1.0, 1.0), ([0, 0, 0], 1.0, 1.0)], T,
    [-3, 0, 0], X, {"hits": [3 - rho2, 3 + rho2], "normals": [[-1, 0, 0], [1, 0, 0]]},
    note=f"density 2: iso radius {rho2:.6f} R against {rho1:.6f} R for one ball "
         f"(volume ratio {(rho2 / rho1) ** 3:.3f})")
p = 0.3
h2 = math.sqrt(rho2**2 - p**2)
add("two balls with the same centre, off-centre ray", [([1, 2, 3], 2.0, 1.0), ([1, 2, 3], 2.0, 1.0)],
    T, [-5, 2 + 2 * p, 3], X, {"hits": [6 - 2 * h2, 6 + 2 * h2], "normals": None})
add("three coincident balls, one negative", [([0, 0, 0], 1.0, 1.5), ([0, 0, 0], 1.0, 1.0),
                                               ([0, 0, 0], 1.0, -1.0)],
    T, [0, -4, 0], [0, 1, 0], {"hits": [4 - math.sqrt(iso_x(T / mpmath.mpf(1.5))),
                                         4 + math.sqrt(iso_x(T / mpmath.mpf(1.5)))],
                                "normals": [[0, -1, 0], [0, 1, 0]]})

# --- a negative ball carving a hollow: four crossings --------------------------------------
hollow = [([0, 0, 0], 3.0, 1.0), ([0, 0, 0], 1.0, -1.0)]
add("negative ball carves a hollow", hollow, T, [-5, 0, 0], X,
    note="outer wall, hollow's wall, hollow's wall, outer wall")
add("negative ball carves a hollow, ray starting in the hollow", hollow, T, [0, 0, 0],
    [0.6, 0.8, 0.0])
add("off-centre hollow wall", [([0, 0, 0], 3.0, 1.0), ([0.4, 0, 0], 1.2, -1.3)], T,
    [-5, 0.25, 0.1], X)

# --- tangent rays: a double root ------------------------------------------------------------
rt = rho1  # one ball R = 1: the iso-sphere has radius 1/2
add("tangent to the iso-surface", [([0, 0, 0], 1.0, 1.0)], T, [-3, rt, 0], X,
    {"hit_or_miss": [3.0], "t_tol": 1e-6}, note="double root at the touching point")
for delta, label in [(1e-6, "just inside"), (-1e-6, "just outside")]:
    y = rt * (1 - delta)
    hh = math.sqrt(rt**2 - y**2) if delta > 0 else 0.0
    expect = {"hits": [3 - hh, 3 + hh], "normals": None} if delta > 0 else {"miss": True}
    add(f"tangent {label} by 1e-6 of the iso radius", [([0, 0, 0], 1.0, 1.0)], T, [-3, y, 0],
        X, expect)
pair = [([-0.4, 0, 0], 1.0, 1.0), ([0.4, 0, 0], 1.0, 1.0)]
# Along x at height z the field of the pair peaks at x = 0, where each ball is at
# distance^2 0.16 + z^2: the ray touches where 2 C(0.16 + z^2) = T.
zt = mpmath.sqrt(iso_x(T / 2) - mpmath.mpf("0.16"))
add("tangent to the iso-surface of two balls", pair, T, [-3, 0, float(zt)], X,
    {"hit_or_miss": [3.0], "t_tol": 1e-6},
    note="touches the neck of a two-ball blob, where both balls add to the field")

# --- a ray through a centre; a ray starting inside --------------------------------------
blob = [([0, 0, 0], 1.0, 1.0), ([0.8, 0.1, 0], 0.9, 0.8), ([0.3, 0.7, 0.2], 0.7, 1.2)]
add("ray through a centre of a blob", blob, T, [0.8 - 3 * 0.6, 0.1 - 3 * 0.8, 0], [0.6, 0.8, 0])
add("ray starting inside the surface", blob, T, [0.1, 0.05, 0.0], [0.3, -0.4, 0.5],
    note="the first crossing after t_min leaves the surface")
add("ray starting inside, t_min past the start", blob, T, [0.1, 0.05, 0.0], [0.3, -0.4, 0.5],
    t_min=0.2)
add("ray starting exactly on the surface", [([0, 0, 0], 1.0, 1.0)], T, [-0.5, 0, 0], X,
    {"hits": [1.0], "normals": [[1, 0, 0]]}, note="t_min = 0 on the surface: the exit is next")

# --- chord ends -------------------------------------------------------------------------------
add("crossing on another ball's chord end", [([0, 0, 0], 1.0, 1.0), ([2.0, 0, 0], 1.5, 1.0)], T,
    [-3, 0, 0], X, note="ball 2's sphere passes through the first crossing (t = 2.5), where "
                        "its field is 0")
add("ray tangent to a ball's sphere", [([0, 0, 0], 1.0, 1.0), ([0, 1.2, 0], 0.5, 1.0)], T,
    [-3, 0.7, 0], X, note="ball 2's chord has length 0")
add("ray starting on a chord end", [([0, 0, 0], 1.0, 1.0), ([0.5, 0, 0], 1.0, 0.6)], T,
    [-1.0, 0, 0], X)

# --- scales: a tiny ball in a large one; very many balls along a ray ------------------------
scale_balls = [([0, 0, 0], 1000.0, 0.1), ([0, 0, 500.0], 1e-3, 1.0)]
add("tiny ball inside a large weak one", scale_balls, T, [-2000.0, 0, 500.0], X,
    note="ball radii 1e-3 and 1e3; the large ball alone stays below T")
add("large ball, tiny ball touching its surface", [([0, 0, 0], 1000.0, 1.0), ([500.0, 0, 0], 1e-2, 1.0)],
    T, [-2000.0, 0, 0], X)
row = [([0.4 * k, 0, 0], 1.0, 0.7) for k in range(300)]
add("300 balls along the ray", row, T, [-3, 0, 0], X,
    note="more chords than one window holds: entry, then the far exit")
add("300 balls along the ray, from inside", row, T, [60.0, 0.1, 0.0], X, t_min=0.0)
add("300 balls across the ray", row, T, [61.0, -5, 0.2], [0.0, 1.0, 0.0])

out = Path(__file__).with_name("metaballs_hard.json")
# One case a line: the 300-ball cases would run to thousands of lines indented.
out.write_text("[\n" + ",\n".join(json.dumps(c) for c in cases) + "\n]\n")
print(f"{len(cases)} cases -> {out}")
