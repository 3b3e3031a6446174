"""Planar rational Bezier pieces as the curves a vector format can hold exactly: lines,
quadratic and cubic Beziers, elliptical arcs; anything else as cubics fitted within a
stated tolerance.

A piece is (k, 3) homogeneous control points (w x, w y, w). Polynomial pieces (equal
weights) of degree <= 3 are written as they are. A rational quadratic whose normalised
middle weight w = w1 / sqrt(w0 w2) is below 1 is an ellipse arc (Lee 1987): with
M = (P0 + P2) / 2 its centre is C = (M - w^2 P1) / (1 - w^2), the half angle phi of the
arc has cos(phi) = w, and the conjugate semi-diameters are a = (M - C) / cos(phi) and
b = (P2 - P0) / (2 sin(phi)); the principal radii are the singular values of [a b] and
the rotation its major axis, both in closed form (`ellipse_arc`). A piece lying on a line (a circle seen edge-on, any curve
in a plane seen edge-on) is written as lines (`flat_lines`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _kernel, bernstein

# Weights equal to this relative precision make a piece polynomial.
POLYNOMIAL_WEIGHTS = 1e-12

# Arcs flatter than this (1 - w) are written as fitted cubics: their centre and radii
# lose all precision as w -> 1 (the arc tends to a parabola).
MIN_ARC_BEND = 1e-6

# An ellipse whose minor radius is below this fraction of its major one is a circle seen
# edge-on: SVG arcs with a zero radius are drawn as straight lines between the ends,
# which would lose an arc that runs out and back along its line.
EDGE_ON_RATIO = 1e-9

# A piece whose control points all lie within this fraction of the drawing tolerance of
# one line lies that close to it (it stays in their hull): it is drawn as lines along
# it. A tenth, as the coordinates' rounding in the file.
FLAT_FRACTION = 0.1

# Halvings of a flat piece that runs out and back along its line, until each part's
# control points advance one way or span at most FLAT_FRACTION of the tolerance along
# it (the part holding the turn halves its span a step: 2^-40 of a piece's length is far
# below any tolerance; deeper than that, it is fitted).
FLAT_MAX_DEPTH = 40

# Fitting: error samples per cubic, and the deepest subdivision (2^12 cubics per piece).
FIT_SAMPLES = 16
FIT_MAX_DEPTH = 12


@dataclass(frozen=True)
class Line:
    end: np.ndarray


@dataclass(frozen=True)
class Quadratic:
    control: np.ndarray
    end: np.ndarray


@dataclass(frozen=True)
class Cubic:
    control1: np.ndarray
    control2: np.ndarray
    end: np.ndarray


@dataclass(frozen=True)
class Arc:
    radii: tuple[float, float]
    rotation_degrees: float
    large_arc: bool
    sweep: bool  # True: drawn with increasing angle in the (x, y) frame
    end: np.ndarray


def cartesian(points: np.ndarray) -> np.ndarray:
    return points[:, :2] / points[:, 2:]


def evaluate(points: np.ndarray, s) -> np.ndarray:
    """Points (n, 2) of the rational piece at parameters s."""
    s = np.atleast_1d(np.asarray(s, dtype=np.float64))
    h = np.stack([bernstein.evaluate(points[:, c], s) for c in range(3)], axis=1)
    return h[:, :2] / h[:, 2:]


def evaluate_segments(segments: list[np.ndarray], s: np.ndarray) -> np.ndarray:
    """Points (n, k, 2) of n rational pieces (each (size, 3): w x, w y, w) at the k
    parameters s, by de Casteljau in the kernel: one call for all of a drawing's
    pieces (one numpy evaluation a piece took half of a large drawing's SVG time)."""
    if not segments:
        return np.zeros((0, len(s), 2))
    size = np.array([len(seg) for seg in segments], dtype=np.int64)
    first = np.cumsum(size) - size
    rows = np.ascontiguousarray(np.concatenate(segments), dtype=np.float64)
    at = np.ascontiguousarray(np.broadcast_to(np.asarray(s, dtype=np.float64), (len(segments), len(s))))
    return _kernel.curve_points(rows, first, size, np.arange(len(segments), dtype=np.int64), at)


def derivative(points: np.ndarray, s: float) -> np.ndarray:
    """d/ds of the rational piece at s (quotient rule)."""
    h = np.array([bernstein.evaluate(points[:, c], s) for c in range(3)]).reshape(3)
    dh = np.array([bernstein.evaluate(bernstein.derivative(points[:, c]), s) for c in range(3)]).reshape(3)
    return (dh[:2] - h[:2] / h[2] * dh[2]) / h[2]


def _is_polynomial(points: np.ndarray) -> bool:
    w = points[:, 2]
    return bool(np.all(np.abs(w - w[0]) <= POLYNOMIAL_WEIGHTS * abs(w[0])))


def ellipse_arc(points: np.ndarray) -> Arc | None:
    """The piece as an SVG elliptical arc if it is a rational quadratic ellipse arc."""
    if len(points) != 3:
        return None
    w0, w1, w2 = points[:, 2]
    w = w1 / math.sqrt(w0 * w2)
    if not (0.0 < w < 1.0 - MIN_ARC_BEND):
        return None
    p0, p1, p2 = cartesian(points)
    m = 0.5 * (p0 + p2)
    centre = (m - w * w * p1) / (1.0 - w * w)
    phi = math.acos(w)
    a = (m - centre) / math.cos(phi)
    b = (p2 - p0) / (2.0 * math.sin(phi))
    # The ellipse is centre + a cos(t) + b sin(t): its radii are the singular values of
    # [a b], its major axis the direction that M M^T = [[p, q], [q, r]] stretches most,
    # at 0.5 atan2(2 q, p - r). In closed form: numpy's SVD of a 2 x 2 matrix took a
    # third of an SVG's writing time. The minor radius comes from the determinant
    # (sigma_1 sigma_2 = |det|), not from a difference that cancels for flat ellipses.
    p = a[0] * a[0] + b[0] * b[0]
    r = a[1] * a[1] + b[1] * b[1]
    q = a[0] * a[1] + b[0] * b[1]
    cross = a[0] * b[1] - a[1] * b[0]
    major = math.sqrt(0.5 * (p + r) + math.hypot(0.5 * (p - r), q))
    minor = abs(cross) / major if major > 0.0 else 0.0
    if minor <= EDGE_ON_RATIO * major:
        return None  # a circle seen edge-on: flat_lines follows it along the line
    rotation = math.degrees(0.5 * math.atan2(2.0 * q, p - r))
    # Angle runs from -phi to +phi through a: counter-clockwise if a x b > 0.
    sweep = cross > 0
    return Arc((float(major), float(minor)), rotation, 2 * phi > math.pi, sweep, p2)


def _hermite_cubic(points: np.ndarray) -> np.ndarray:
    """The cubic with the piece's ends and end tangents: control points (4, 2)."""
    p = evaluate(points, [0.0, 1.0])
    d0, d1 = derivative(points, 0.0), derivative(points, 1.0)
    return np.array([p[0], p[0] + d0 / 3.0, p[1] - d1 / 3.0, p[1]])


def fit_cubics(points: np.ndarray, tolerance: float, depth: int = 0) -> list[Cubic]:
    """Cubics within `tolerance` of the piece: Hermite cubics on halves until each is
    within tolerance at FIT_SAMPLES parameters (same-parameter distance, which bounds
    the distance between the curves from above)."""
    c = _hermite_cubic(points)
    s = np.linspace(0.0, 1.0, FIT_SAMPLES + 2)[1:-1]
    basis = np.stack([(1 - s) ** 3, 3 * s * (1 - s) ** 2, 3 * s * s * (1 - s), s ** 3], axis=1)
    error = np.max(np.linalg.norm(basis @ c - evaluate(points, s), axis=1))
    if error <= tolerance or depth >= FIT_MAX_DEPTH:
        return [Cubic(c[1], c[2], c[3])]
    left, right = split(points, 0.5)
    return fit_cubics(left, tolerance, depth + 1) + fit_cubics(right, tolerance, depth + 1)


def split(points: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    pieces = [bernstein.split(points[:, c], t) for c in range(3)]
    return (np.column_stack([p[0] for p in pieces]), np.column_stack([p[1] for p in pieces]))


def restrict(points: np.ndarray, a: float, b: float) -> np.ndarray:
    if a == 0.0 and b == 1.0:
        return points
    return np.column_stack([bernstein.restrict(points[:, c], a, b) for c in range(points.shape[1])])


def flat_lines(points: np.ndarray, tolerance: float) -> list[Line] | None:
    """The piece as lines if it lies on one line within FLAT_FRACTION of the tolerance,
    else None. A part whose control points advance monotonically along the line is
    exactly the segment between its ends (with positive weights its coordinate along the
    line has no more turns than its control points'); a part that turns back is halved
    until each half advances one way, or spans at most FLAT_FRACTION of the tolerance
    along the line (the part holding the turn)."""
    p = cartesian(points)
    chord = p[-1] - p[0]
    if not np.hypot(*chord) > 0.0:
        far = np.argmax(np.hypot(*(p - p[0]).T))
        chord = p[far] - p[0]
    length = float(np.hypot(*chord))
    if not length > 0.0:
        return None
    along = chord / length
    across = np.abs((p - p[0]) @ np.array([-along[1], along[0]]))
    if across.max() > FLAT_FRACTION * tolerance:
        return None
    lines: list[Line] = []
    start = p[0]  # of the line being drawn

    def advance(piece: np.ndarray, depth: int) -> bool:
        q = cartesian(piece)
        u = q @ along
        steps = np.diff(u)
        # A part holding the turn within FLAT_FRACTION of the tolerance along the line
        # ends its line: the curve's turn lies inside its control points' span.
        if np.all(steps >= 0.0) or np.all(steps <= 0.0) or np.ptp(u) <= FLAT_FRACTION * tolerance:
            nonlocal start
            end = q[-1]
            # A part that goes on the way the line goes extends it.
            if lines and float((lines[-1].end - start) @ along) * float((end - lines[-1].end) @ along) > 0.0:
                lines[-1] = Line(end)
            else:
                if lines:
                    start = lines[-1].end
                lines.append(Line(end))
            return True
        if depth >= FLAT_MAX_DEPTH:
            return False
        left, right = split(piece, 0.5)
        return advance(left, depth + 1) and advance(right, depth + 1)

    return lines if advance(points, 0) else None


def path_pieces(points: np.ndarray, tolerance: float) -> list:
    """The piece as Line / Quadratic / Cubic / Arc commands from its start point."""
    degree = len(points) - 1
    if degree == 1:  # rational or not, a degree-1 piece is a straight segment
        return [Line(cartesian(points)[1])]
    if _is_polynomial(points):
        p = cartesian(points)
        if degree == 2:
            return [Quadratic(p[1], p[2])]
        if degree == 3:
            return [Cubic(p[1], p[2], p[3])]
    else:
        arc = ellipse_arc(points)
        if arc is not None:
            return [arc]
    return flat_lines(points, tolerance) or fit_cubics(points, tolerance)
