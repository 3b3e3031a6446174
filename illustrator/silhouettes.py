"""Silhouettes (contour generators) of curved faces in an orthographic view (DESIGN.md,
"Silhouettes").

On a rational patch H(s, t) (homogeneous), the contour for the view direction d is the
zero set of g(s, t) = det[E, H, H_s, H_t] with E = (d, 0): a polynomial of degree
(3m - 1, 3n - 1) in Bernstein form, built exactly from products of the patch's
Bernstein functions. It is traced on [0, 1]^2 from its roots on the patch's four sides
(and from sign changes inside, for closed loops) by predictor-corrector steps, cut to
the face's trim loops, and written as 3D cubic Hermite segments within the drawing
tolerance. Where the contour is an iso-parametric line (a cylinder or cone seen from the
side) it is written exactly, as the patch's own iso-curve.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .roots import roots as bernstein_roots
from .errors import ZeroPolynomialError

# Patches whose control points lie within this fraction of their size of one plane have
# no contour (a plane seen at any angle), so they are skipped.
FLATNESS = 1e-12

# Tracing: largest step (in patch parameters), the turn of the tangent per step (radians)
# beyond which the step is halved, corrector iterations, and a step cap per curve.
MAX_STEP = 0.05
MAX_TURN = math.radians(8.0)
CORRECTOR_STEPS = 6
MAX_TRACE_STEPS = 20000

# A contour point whose parameters agree with an iso-line's within this is on it.
ISO_TOLERANCE = 1e-9

# Closed contours inside a patch are searched for on a grid of this many cells per side.
LOOP_GRID = 8

# A closed-contour seed this close (in patch parameters) to a curve already traced, or
# to a side that is a contour line itself, lies on that curve: a traced polyline's chords
# stay within MAX_STEP * MAX_TURN / 8 (under 1e-3) of the contour, so a cell it crosses
# between two of its points still holds a sign change of g on it. Seeding there would
# trace the same curve again (drawn twice, and chained back and forth), or walk along a
# collapsed side (a sphere's pole) where g is rounding noise of either sign.
LOOP_SEED_CLEARANCE = 2e-3


@functools.lru_cache(maxsize=None)
def _binomials(n: int) -> np.ndarray:
    """C(n, k) for k = 0..n (cached; callers must not modify it)."""
    out = np.array([math.comb(n, k) for k in range(n + 1)], dtype=np.float64)
    out.flags.writeable = False
    return out


@functools.lru_cache(maxsize=None)
def _binomial_grid(m: int, n: int) -> np.ndarray:
    out = np.outer(_binomials(m), _binomials(n))
    out.flags.writeable = False
    return out


def product2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of two bivariate Bernstein polynomials (coefficient grids): scaled by the
    binomials, the product is a 2D convolution; unscaled by those of the sum degree."""
    (m1, n1), (m2, n2) = (a.shape[0] - 1, a.shape[1] - 1), (b.shape[0] - 1, b.shape[1] - 1)
    sa = a * _binomial_grid(m1, n1)
    sb = b * _binomial_grid(m2, n2)
    out = np.zeros((m1 + m2 + 1, n1 + n2 + 1))
    for i in range(m2 + 1):
        for j in range(n2 + 1):
            out[i:i + m1 + 1, j:j + n1 + 1] += sb[i, j] * sa
    return out / _binomial_grid(m1 + m2, n1 + n2)


def contour_coefficients(H: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Bernstein coefficients of det[(d, 0), H, H_s, H_t] for a homogeneous net
    H (m+1, n+1, 4)."""
    m, n = H.shape[0] - 1, H.shape[1] - 1
    Hs = m * (H[1:] - H[:-1])  # (m, n+1, 4): degree (m-1, n)
    Ht = n * (H[:, 1:] - H[:, :-1])  # (m+1, n, 4): degree (m, n-1)
    # Expand along the row E = (d, 0): sum_k (-1)^k d_k det3 of H, Hs, Ht without column k.
    g = None
    for k in range(3):
        cols = [c for c in range(4) if c != k]
        det3 = None
        for sign, (p, q, r) in ((1, (0, 1, 2)), (-1, (1, 0, 2)), (1, (2, 0, 1))):
            a, b, c = cols[p], cols[q], cols[r]
            # a-th column of H times (Hs_b Ht_c - Hs_c Ht_b)
            minor = product2(Hs[..., b], Ht[..., c]) - product2(Hs[..., c], Ht[..., b])
            term = sign * product2(H[..., a], minor)
            det3 = term if det3 is None else det3 + term
        term = ((-1) ** k) * d[k] * det3
        g = term if g is None else g + term
    return g


def _basis(n: int, s: float) -> np.ndarray:
    """Bernstein basis of degree n at s (by powers: the degrees here stay below 30, and
    the contour is polished by Newton on these values, not on their rounding)."""
    powers = s ** np.arange(n + 1)
    return _binomials(n) * powers * ((1 - s) ** np.arange(n + 1))[::-1]


def _basis_matrix(n: int, s: np.ndarray) -> np.ndarray:
    """Rows: the basis at each of the parameters s."""
    k = np.arange(n + 1)
    return _binomials(n) * s[:, None] ** k * (1 - s[:, None]) ** (n - k)


@dataclass
class Contour:
    """g and its partial derivatives, evaluated by Bernstein bases."""

    g: np.ndarray

    def __post_init__(self):
        M, N = self.g.shape[0] - 1, self.g.shape[1] - 1
        self.gs = M * (self.g[1:] - self.g[:-1]) if M > 0 else np.zeros((1, N + 1))
        self.gt = N * (self.g[:, 1:] - self.g[:, :-1]) if N > 0 else np.zeros((M + 1, 1))
        self.scale = float(np.max(np.abs(self.g))) or 1.0

    def value(self, s, t):
        return _basis(self.g.shape[0] - 1, s) @ self.g @ _basis(self.g.shape[1] - 1, t)

    def gradient(self, s, t):
        return np.array([_basis(self.gs.shape[0] - 1, s) @ self.gs @ _basis(self.gs.shape[1] - 1, t),
                         _basis(self.gt.shape[0] - 1, s) @ self.gt @ _basis(self.gt.shape[1] - 1, t)])

    def correct(self, p: np.ndarray) -> np.ndarray:
        """Newton steps along the gradient onto g = 0."""
        for _ in range(CORRECTOR_STEPS):
            f = self.value(*p)
            grad = self.gradient(*p)
            gg = grad @ grad
            if gg == 0.0:
                break
            step = f / gg * grad
            p = p - step
            if np.abs(step).max() <= 1e-15:
                break
        return p


def _edge_roots(coeffs: np.ndarray, noise: float) -> np.ndarray | None:
    """Roots of g along one side; None when g vanishes along the whole side (within
    noise): the side itself is a contour line."""
    if np.max(np.abs(coeffs)) <= noise:
        return None
    try:
        return bernstein_roots(coeffs)
    except ZeroPolynomialError:
        return None


def trace_patch(g: np.ndarray, reference: float) -> tuple[list[np.ndarray], list[tuple[str, float]]]:
    """Contour polylines of one patch in its parameters, and the patch sides that are
    contour lines themselves, as ('s', value) or ('t', value) iso-lines. `reference` is
    the size g would have on a patch seen face on (its coordinates cubed): g vanishing
    against it means the patch is seen edge-on everywhere, and its edges are its
    outline."""
    contour = Contour(g)
    noise = 64 * np.finfo(float).eps * max(contour.scale, reference) * sum(g.shape)
    if np.all(np.abs(g) <= noise):
        return [], []
    if np.all(g > noise) or np.all(g < -noise):
        return [], []
    sides = {("t", 0.0): g[:, 0], ("t", 1.0): g[:, -1], ("s", 0.0): g[0, :], ("s", 1.0): g[-1, :]}
    starts, iso = [], []
    for (axis, value), coeffs in sides.items():
        r = _edge_roots(coeffs, noise)
        if r is None:
            iso.append((axis, value))
            continue
        for x in r:
            starts.append(np.array([x, value]) if axis == "t" else np.array([value, x]))
    iso_sides = set(iso)

    def on_iso_side(p):
        return any((axis == "s" and abs(p[0] - v) <= ISO_TOLERANCE) or
                   (axis == "t" and abs(p[1] - v) <= ISO_TOLERANCE) for axis, v in iso_sides)

    starts = [p for p in starts if not on_iso_side(p)]
    curves, used = [], [False] * len(starts)
    for k, p0 in enumerate(starts):
        if used[k]:
            continue
        used[k] = True
        curve = _trace(contour, p0)
        if curve is None:
            continue
        end = curve[-1]
        for j, q in enumerate(starts):
            if not used[j] and np.abs(q - end).max() <= 1e-6:
                used[j] = True
        curves.append(curve)
    curves += _closed_loops(contour, curves, iso_sides)
    # A traced curve along an iso-line (a cylinder's generator) is that iso-line, exactly,
    # if g vanishes along all of it. A trace that barely moved (from a corner where two
    # sides' roots meet, straight out of the square) is no line at all: taken for an
    # iso-line it became a whole spurious silhouette along a knot line.
    traced = []
    for c in curves:
        if np.ptp(c, axis=0).max() <= ISO_TOLERANCE:
            continue
        for axis in (0, 1):
            value = float(np.mean(c[:, axis]))
            if np.ptp(c[:, axis]) <= ISO_TOLERANCE and _vanishes_along(g, axis, value, noise):
                iso.append(("s" if axis == 0 else "t", value))
                break
        else:
            traced.append(c)
    return traced, iso


def _vanishes_along(g: np.ndarray, axis: int, value: float, noise: float) -> bool:
    """Whether g is zero (within noise) on the whole iso-line s = value (axis 0) or
    t = value (axis 1)."""
    along = _basis(g.shape[0] - 1, value) @ g if axis == 0 else g @ _basis(g.shape[1] - 1, value)
    return bool(np.max(np.abs(along)) <= noise)


def _inward(p: np.ndarray, tangent: np.ndarray) -> np.ndarray:
    """Orient a tangent at a boundary point into the square."""
    inward = np.zeros(2)
    for a in range(2):
        if p[a] <= 1e-12:
            inward[a] = 1.0
        elif p[a] >= 1 - 1e-12:
            inward[a] = -1.0
    return tangent if tangent @ inward >= 0 else -tangent


def _trace(contour: Contour, p0: np.ndarray, closed_start: bool = False) -> np.ndarray | None:
    grad = contour.gradient(*p0)
    if not np.any(grad):
        return None
    tangent = np.array([-grad[1], grad[0]]) / np.linalg.norm(grad)
    tangent = tangent if closed_start else _inward(p0, tangent)
    points = [p0]
    p, h = p0.copy(), MAX_STEP
    for _ in range(MAX_TRACE_STEPS):
        q = contour.correct(p + h * tangent)
        grad = contour.gradient(*q)
        if not np.any(grad):
            return np.array(points) if len(points) > 1 else None
        t_new = np.array([-grad[1], grad[0]]) / np.linalg.norm(grad)
        if t_new @ tangent < 0:
            t_new = -t_new
        moved = np.linalg.norm(q - p)
        turn = math.acos(max(-1.0, min(1.0, float(t_new @ tangent))))
        if (turn > MAX_TURN or moved > 2 * h) and h > 1e-9:
            h *= 0.5
            continue
        if np.any(q < 0.0) or np.any(q > 1.0):
            points.append(_exit_point(contour, p, q))
            return np.array(points)
        points.append(q)
        if closed_start and len(points) > 3 and np.linalg.norm(q - p0) <= h:
            points[-1] = p0.copy()
            return np.array(points)
        tangent, p = t_new, q
        if turn < 0.25 * MAX_TURN:
            h = min(MAX_STEP, 1.5 * h)
    return np.array(points)


def _exit_point(contour: Contour, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Where the contour leaves the square between p (inside) and q (outside): the
    crossing of the segment with the square, projected onto g = 0 along that side."""
    f = 1.0
    for a in range(2):
        if q[a] < 0.0:
            f = min(f, p[a] / (p[a] - q[a]))
        elif q[a] > 1.0:
            f = min(f, (1.0 - p[a]) / (q[a] - p[a]))
    x = p + f * (q - p)
    axis = 0 if (x[0] <= 1e-12 or x[0] >= 1 - 1e-12) else 1  # the fixed coordinate
    x[axis] = round(x[axis])
    free = 1 - axis
    for _ in range(CORRECTOR_STEPS):
        gv = contour.value(*x)
        gd = contour.gradient(*x)[free]
        if gd == 0.0:
            break
        x[free] = min(1.0, max(0.0, x[free] - gv / gd))
    return x


def _distance_to_polyline(p: np.ndarray, curve: np.ndarray) -> float:
    """Distance in parameters from p to the polyline through the curve's points."""
    if len(curve) == 1:
        return float(np.linalg.norm(p - curve[0]))
    a, b = curve[:-1], curve[1:]
    ab = b - a
    f = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + f[:, None] * ab - p, axis=1)))


def _on_known_contour(p: np.ndarray, curves: list[np.ndarray], iso_sides) -> bool:
    """Whether a seed lies on a curve already traced or on a side that is a contour line
    (within LOOP_SEED_CLEARANCE)."""
    for axis, value in iso_sides:
        if abs(p[0 if axis == "s" else 1] - value) <= LOOP_SEED_CLEARANCE:
            return True
    return any(_distance_to_polyline(p, c) <= LOOP_SEED_CLEARANCE for c in curves)


def _closed_loops(contour: Contour, curves: list[np.ndarray], iso_sides) -> list[np.ndarray]:
    """Contours that never reach the patch's sides: seeded where g changes sign along an
    inner grid line (a closed contour inside the square crosses one if it is larger than
    a cell; the sides' crossings are the traced curves' starts) inside a cell no traced
    curve passes through, away from the contours already known."""
    n = LOOP_GRID
    xs = np.linspace(0.0, 1.0, n + 1)
    g = contour.g
    values = _basis_matrix(g.shape[0] - 1, xs) @ g @ _basis_matrix(g.shape[1] - 1, xs).T
    visited = np.zeros((n, n), dtype=bool)
    for c in curves:
        idx = np.clip((c * n).astype(int), 0, n - 1)
        visited[idx[:, 0], idx[:, 1]] = True
    loops = []
    known = list(curves)
    for i in range(n):
        for j in range(1, n):
            if visited[i, j]:
                continue
            a, b = values[i, j], values[i + 1, j]
            if a * b < 0:
                lo, hi = xs[i], xs[i + 1]
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    if (contour.value(mid, xs[j]) > 0) == (a > 0):
                        lo = mid
                    else:
                        hi = mid
                seed = np.array([0.5 * (lo + hi), xs[j]])
                if _on_known_contour(seed, known, iso_sides):
                    continue
                loop = _trace(contour, seed, closed_start=True)
                if loop is not None and len(loop) > 2:
                    loops.append(loop)
                    known.append(loop)
                    idx = np.clip((loop * n).astype(int), 0, n - 1)
                    visited[idx[:, 0], idx[:, 1]] = True
    return loops


def is_flat(H: np.ndarray) -> bool:
    """All control points on one plane (within FLATNESS of the net's size)."""
    p = (H[..., :3] / H[..., 3:]).reshape(-1, 3)
    centred = p - p.mean(axis=0)
    size = np.abs(centred).max()
    if size == 0.0:
        return True
    return np.linalg.svd(centred, compute_uv=False)[-1] <= FLATNESS * size * math.sqrt(len(p))


# ---- From contour curves to 3D silhouette segments of a face ----

def patch_jet(H: np.ndarray, s: float, t: float):
    """Point and partials of the rational patch at (s, t)."""
    m, n = H.shape[0] - 1, H.shape[1] - 1
    bu, bv = _basis(m, s), _basis(n, t)
    dbu = m * (np.concatenate([[0.0], _basis(m - 1, s)]) - np.concatenate([_basis(m - 1, s), [0.0]]))
    dbv = n * (np.concatenate([[0.0], _basis(n - 1, t)]) - np.concatenate([_basis(n - 1, t), [0.0]]))
    h = np.einsum("i,j,ijc->c", bu, bv, H)
    hs = np.einsum("i,j,ijc->c", dbu, bv, H)
    ht = np.einsum("i,j,ijc->c", bu, dbv, H)
    x = h[:3] / h[3]
    return x, (hs[:3] - x * hs[3]) / h[3], (ht[:3] - x * ht[3]) / h[3]


def iso_curve(H: np.ndarray, axis: str, value: float) -> np.ndarray:
    """The patch's iso-curve s = value (axis 's') or t = value, homogeneous (k, 4): exact."""
    if axis == "s":
        return np.einsum("i,ijc->jc", _basis(H.shape[0] - 1, value), H)
    return np.einsum("j,ijc->ic", _basis(H.shape[1] - 1, value), H)


def hermite_segments(H: np.ndarray, contour: Contour, params: np.ndarray,
                     tolerance: float) -> list[np.ndarray]:
    """3D cubic Hermite segments through the contour points `params`, refined until the
    middle of every segment lies within `tolerance` of the contour's true middle."""
    pts = [np.array(p) for p in params]
    out = []
    k = 0
    while k < len(pts) - 1:
        a, b = pts[k], pts[k + 1]
        xa, sa, ta = patch_jet(H, *a)
        xb, sb, tb = patch_jet(H, *b)
        step = b - a
        # Parameter tangents of the contour at both ends, oriented along the step.
        tan = []
        for p in (a, b):
            g = contour.gradient(*p)
            t = np.array([-g[1], g[0]])
            norm = np.linalg.norm(t)
            t = step if norm == 0 else t / norm * np.linalg.norm(step)
            tan.append(t if t @ step >= 0 else -t)
        da = sa * tan[0][0] + ta * tan[0][1]
        db = sb * tan[1][0] + tb * tan[1][1]
        cubic = np.array([xa, xa + da / 3, xb - db / 3, xb])
        mid = contour.correct(0.5 * (a + b))
        x_mid = patch_jet(H, *mid)[0]
        c_mid = 0.125 * (cubic[0] + 3 * cubic[1] + 3 * cubic[2] + cubic[3])
        if np.linalg.norm(x_mid - c_mid) > tolerance and np.linalg.norm(step) > 1e-9:
            pts.insert(k + 1, mid)
            continue
        out.append(np.column_stack([cubic, np.ones(4)]))
        k += 1
    return out


# Samples along an iso-line silhouette for the trim test, and bisection steps locating
# where a silhouette enters or leaves the face.
TRIM_SAMPLES = 32
TRIM_BISECTION = 40

# Trim tests treat points this close (relative to the face's parameter range) to a loop
# as inside: a silhouette ending on an edge ends on it, not short of it.
TRIM_EPS = 1e-9


def _inside(ray_scene, face: int, patch, st: np.ndarray) -> np.ndarray:
    u = np.asarray(patch.u_map.to_owner(st[:, 0]), dtype=np.float64)
    v = np.asarray(patch.v_map.to_owner(st[:, 1]), dtype=np.float64)
    eps_u = np.full(len(st), TRIM_EPS * abs(patch.u_map.hi - patch.u_map.lo))
    eps_v = np.full(len(st), TRIM_EPS * abs(patch.v_map.hi - patch.v_map.lo))
    faces = np.full(len(st), face, dtype=np.int32)
    return ray_scene.inside(faces, np.ascontiguousarray(u), np.ascontiguousarray(v), eps_u, eps_v).astype(bool)


def _runs(inside: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [a, b] of consecutive True values."""
    runs, start = [], None
    for k, flag in enumerate(inside):
        if flag and start is None:
            start = k
        if not flag and start is not None:
            runs.append((start, k - 1))
            start = None
    if start is not None:
        runs.append((start, len(inside) - 1))
    return runs


def _boundary(test, a: float, b: float, inside_at_a: bool) -> float:
    """Bisect for the change of test() between parameters a and b."""
    for _ in range(TRIM_BISECTION):
        mid = 0.5 * (a + b)
        if test(mid) == inside_at_a:
            a = mid
        else:
            b = mid
    return 0.5 * (a + b)


def face_silhouettes(scene, ray_scene, face_index: int, direction: np.ndarray,
                     tolerance: float) -> list[np.ndarray]:
    """3D silhouette segments, homogeneous (k, 4), of one face in the view direction."""
    from . import bernstein

    face = scene.faces[face_index]
    out, seen = [], set()
    ends_seen = set()

    def keep(segment: np.ndarray) -> bool:
        """Drop pieces shorter than the tolerance (a contour running into a pole) and
        repeats of one iso-line found from two patches (at a seam: u = 0 and u = 2 pi)."""
        p = segment[:, :3] / segment[:, 3:]
        if np.max(np.linalg.norm(p - p[0], axis=1)) <= tolerance:
            return False
        key = tuple(sorted(tuple(np.round(q / tolerance).astype(np.int64)) for q in (p[0], p[-1])))
        if key in ends_seen:
            return False
        ends_seen.add(key)
        return True
    for patch in face.patches:
        H = patch.control_points
        if is_flat(H):
            continue
        g = contour_coefficients(H, direction)
        reference = float(np.max(np.abs(H))) ** 3
        traced, iso = trace_patch(g, reference)
        for axis, value in iso:
            owner = (patch.u_map if axis == "s" else patch.v_map).to_owner(value)
            other = patch.v_map if axis == "s" else patch.u_map
            key = (axis, round(float(owner), 9), round(float(other.lo), 9), round(float(other.hi), 9))
            if key in seen:  # the shared side of two patches of the face
                continue
            seen.add(key)
            curve = iso_curve(H, axis, value)
            params = np.linspace(0.0, 1.0, TRIM_SAMPLES + 1)
            st = np.column_stack([np.full_like(params, value), params] if axis == "s"
                                 else [params, np.full_like(params, value)])
            flags = _inside(ray_scene, face_index, patch, st)

            def test(x, axis=axis, value=value):
                p = np.array([[value, x]] if axis == "s" else [[x, value]])
                return bool(_inside(ray_scene, face_index, patch, p)[0])

            for a, b in _runs(flags):
                lo = params[a] if a == 0 else _boundary(test, params[a], params[a - 1], True)
                hi = params[b] if b == len(params) - 1 else _boundary(test, params[b], params[b + 1], True)
                if hi > lo:
                    piece = np.column_stack([bernstein.restrict(curve[:, c], lo, hi) for c in range(4)])
                    if keep(piece):
                        out.append(piece)
        contour = Contour(g)
        for curve in traced:
            flags = _inside(ray_scene, face_index, patch, curve)
            for a, b in _runs(flags):
                run = list(curve[a:b + 1])
                # Extend the run to where the contour crosses the trim loop.
                for end, neighbour in ((a, a - 1), (b, b + 1)):
                    if 0 <= neighbour < len(curve):
                        p_in, p_out = curve[end], curve[neighbour]

                        def test(f, p_in=p_in, p_out=p_out):
                            p = contour.correct(p_in + f * (p_out - p_in))
                            return bool(_inside(ray_scene, face_index, patch, p[None])[0])

                        f = _boundary(test, 0.0, 1.0, True)
                        point = contour.correct(p_in + f * (p_out - p_in))
                        if end == a:
                            run.insert(0, point)
                        else:
                            run.append(point)
                if len(run) >= 2:
                    pieces = hermite_segments(H, contour, np.array(run), tolerance)
                    p = np.concatenate([q[:, :3] for q in pieces])
                    if np.max(np.linalg.norm(p - p[0], axis=1)) > tolerance:
                        out.extend(pieces)
    return out


def silhouette_segments(scene, view, tolerance: float) -> list[tuple[int, np.ndarray]]:
    """(face, homogeneous 3D segment) for every silhouette piece of the scene's curved
    faces in the view."""
    from .rays import ray_scene

    if scene.patch_count == 0:
        return []
    rs = ray_scene(scene)
    out = []
    for index, face in enumerate(scene.faces):
        if face.surface_type == "plane":
            continue
        for seg in face_silhouettes(scene, rs, index, view.direction, tolerance):
            out.append((index, seg))
    return out
