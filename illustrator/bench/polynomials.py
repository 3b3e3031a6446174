"""Test and bench polynomials in Bernstein form, built exactly and rounded once.

A polynomial made from chosen roots is multiplied out in exact rationals; rounding its
coefficients to doubles moves the roots slightly, so every comparison is against the
oracle's roots of the rounded (given) coefficients, not against the chosen roots.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import comb

import numpy as np


@dataclass(frozen=True)
class Polynomial:
    """Bernstein coefficients (exact doubles) on the interval [lo, hi]."""

    coeffs: tuple[float, ...]
    lo: float = 0.0
    hi: float = 1.0

    @property
    def degree(self) -> int:
        return len(self.coeffs) - 1


def bernstein_product(f: list[Fraction], g: list[Fraction]) -> list[Fraction]:
    """f g in Bernstein form on [0, 1], exactly."""
    m, n = len(f) - 1, len(g) - 1
    out = [Fraction(0)] * (m + n + 1)
    for i, fi in enumerate(f):
        for j, gj in enumerate(g):
            out[i + j] += Fraction(comb(m, i) * comb(n, j), comb(m + n, i + j)) * fi * gj
    return out


def from_factors(real_roots=(), complex_pairs=(), scale=1) -> list[Fraction]:
    """Exact Bernstein coefficients on [0, 1] of scale * prod (t - r) * prod ((t - p)^2 + q^2)
    for real roots r and complex pairs p +- i q (all taken as exact rationals)."""
    f = [Fraction(scale)]
    for r in real_roots:
        r = Fraction(r)
        f = bernstein_product(f, [-r, 1 - r])
    for p, q in complex_pairs:
        p, q = Fraction(p), Fraction(q)
        # (t - p)^2 + q^2 = (p^2 + q^2) B0 + (p^2 + q^2 - p) B1 + ((1 - p)^2 + q^2) B2
        f = bernstein_product(f, [p * p + q * q, p * p + q * q - p, (1 - p) ** 2 + q * q])
    return f


def rounded(coeffs) -> tuple[float, ...]:
    return tuple(float(v) for v in coeffs)


def random_from_roots(rng: np.random.Generator, degree: int) -> tuple[float, ...]:
    """A random number of real roots uniform in (0, 1); the rest of the degree made of
    complex pairs near the interval and, for odd leftovers, one real root outside it.
    The scale is log-uniform over six decades."""
    inside = int(rng.integers(0, degree + 1))
    pairs = [(rng.uniform(-0.5, 1.5), rng.uniform(0.01, 1.0)) for _ in range((degree - inside) // 2)]
    outside = [rng.choice([-1, 1]) * rng.uniform(0.2, 2.0) + (rng.random() < 0.5)
               for _ in range((degree - inside) % 2)]
    outside = [r if not 0 <= r <= 1 else r + 2 for r in outside]
    real = list(rng.uniform(0.0, 1.0, inside)) + outside
    return rounded(from_factors(real, pairs, scale=10 ** rng.uniform(-3, 3)))


def random_normal(rng: np.random.Generator, degree: int) -> tuple[float, ...]:
    """Independent standard normal coefficients (often few or no roots)."""
    return tuple(float(v) for v in rng.standard_normal(degree + 1))


def random_interval(rng: np.random.Generator) -> tuple[float, float]:
    """lo uniform in [-5, 5], length log-uniform in [0.01, 100]."""
    lo = float(rng.uniform(-5, 5))
    return lo, lo + float(10 ** rng.uniform(-2, 2))


def random_set(seed: int, count: int, degrees: range | list[int]) -> list[Polynomial]:
    """count polynomials with degrees drawn from `degrees`, alternating roots-first and
    normal coefficients, each on its own random interval; reproducible from seed."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        degree = int(rng.choice(list(degrees)))
        coeffs = random_from_roots(rng, degree) if i % 2 == 0 else random_normal(rng, degree)
        out.append(Polynomial(coeffs, *random_interval(rng)))
    return out


def wilkinson(degree: int) -> Polynomial:
    """Roots k / degree for k = 1 .. degree on [0, 1], rounded."""
    return Polynomial(rounded(from_factors([Fraction(k, degree) for k in range(1, degree + 1)])))


def double_root(at=Fraction(1, 3), others=(Fraction(3, 4),)) -> Polynomial:
    return Polynomial(rounded(from_factors([at, at, *others])))


def clustered(center=Fraction(1, 2), spacing=Fraction(1, 10**6), count=4, degree=10) -> Polynomial:
    """count roots spacing apart around center; the rest of the degree (which must be
    even) complex pairs above the interval."""
    if (degree - count) % 2:
        raise ValueError("clustered: degree - count must be even")
    real = [center + (k - Fraction(count - 1, 2)) * Fraction(spacing) for k in range(count)]
    pairs = [(Fraction(k + 1, degree), Fraction(1, 3)) for k in range((degree - count) // 2)]
    return Polynomial(rounded(from_factors(real, pairs)))
