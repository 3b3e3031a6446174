"""Independent answers for the root solver: exact arithmetic, then mpmath at 50 digits.

The oracle shares nothing with the kernel's method. The given double coefficients are
turned into an exact integer polynomial; its multiple factors are removed by an exact
gcd; its real roots in [0, 1] are isolated by Descartes' rule of signs on exact integer
Bernstein coefficients (a count of 0 or 1 sign changes is a proof); each isolated root
is then polished by safeguarded Newton steps in mpmath. Every decision (how many roots,
where they are, their multiplicity) is made in exact arithmetic; only the final digits
come from floating point, at 50 digits.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import comb, lcm

import mpmath

DIGITS = 50

# Primes for the modular square-freeness test: if gcd(P, P') is constant modulo a prime
# not dividing the leading coefficient, it is constant over the rationals.
_PRIMES = (2**61 - 1, 2**31 - 1)


@dataclass(frozen=True)
class Root:
    """A real root x of the polynomial, to DIGITS digits, with its multiplicity."""

    x: mpmath.mpf
    multiplicity: int


def exact(coeffs) -> list[Fraction]:
    """The coefficients as exact rationals (a double converts without rounding)."""
    return [v if isinstance(v, Fraction) else Fraction(float(v)) for v in coeffs]


def bernstein_to_power(coeffs) -> list[Fraction]:
    """Power-basis coefficients a_j (lowest first) of sum_k c_k B_k^n(t), exactly."""
    c = exact(coeffs)
    n = len(c) - 1
    a = [Fraction(0)] * (n + 1)
    for k, ck in enumerate(c):
        if ck:
            for j in range(k, n + 1):
                a[j] += ck * comb(n, k) * comb(n - k, j - k) * (-1) ** (j - k)
    return a


def _trim(p: list) -> list:
    while len(p) > 1 and p[-1] == 0:
        p = p[:-1]
    return p


def _as_integers(p: list[Fraction]) -> list[int]:
    """p times the lcm of its denominators: the same roots, integer coefficients."""
    m = lcm(*(v.denominator for v in p))
    return [int(v * m) for v in p]


def _derivative(p: list) -> list:
    return [j * p[j] for j in range(1, len(p))] or [0]


def _gcd_degree_mod(p: list[int], q: list[int], prime: int) -> int:
    """Degree of gcd(p, q) modulo a prime (polynomials lowest first)."""
    def reduce(v):
        return _trim([x % prime for x in v])

    a, b = reduce(p), reduce(q)
    while b != [0]:
        inv = pow(b[-1], -1, prime)
        while len(a) >= len(b) and a != [0]:
            f = a[-1] * inv % prime
            shift = len(a) - len(b)
            a = reduce([a[i] - f * b[i - shift] if i >= shift else a[i] for i in range(len(a))])
        a, b = b, a
    return len(a) - 1


def _divmod(p: list[Fraction], q: list[Fraction]) -> tuple[list[Fraction], list[Fraction]]:
    p = list(p)
    quotient = [Fraction(0)] * max(1, len(p) - len(q) + 1)
    while len(p) >= len(q) and p != [0]:
        f = p[-1] / q[-1]
        shift = len(p) - len(q)
        quotient[shift] = f
        for i, qi in enumerate(q):
            p[i + shift] -= f * qi
        p = _trim(p[:-1]) if len(p) > 1 else [Fraction(0)]
    return quotient, p


def _gcd(p: list[Fraction], q: list[Fraction]) -> list[Fraction]:
    while q != [0]:
        p, q = q, _divmod(p, q)[1]
    return [v / p[-1] for v in p]


def square_free_factors(p: list[Fraction]) -> list[tuple[list[Fraction], int]]:
    """Yun's decomposition: square-free, pairwise coprime (factor, multiplicity) pairs
    whose product (factor ** multiplicity) is p up to a constant."""
    p = _trim(list(p))
    ints = _as_integers(p)
    dp = _derivative(ints)
    if any(ints[-1] % prime and _gcd_degree_mod(ints, dp, prime) == 0 for prime in _PRIMES):
        return [(p, 1)]
    factors = []
    g = _gcd(p, _derivative(p))
    w = _divmod(p, g)[0]
    multiplicity = 1
    while len(w) > 1:
        y = _gcd(w, g)
        factor = _divmod(w, y)[0]
        if len(factor) > 1:
            factors.append((factor, multiplicity))
        g = _divmod(g, y)[0]
        w = y
        multiplicity += 1
    return factors


def _power_to_bernstein_integers(p: list[int]) -> list[int]:
    """Integer multiples (one common positive factor) of the Bernstein coefficients on
    [0, 1] of the power-basis polynomial p: b_k = sum_{j<=k} p_j C(k,j) / C(n,j)."""
    n = len(p) - 1
    b = [sum(Fraction(p[j] * comb(k, j), comb(n, j)) for j in range(k + 1)) for k in range(n + 1)]
    return _as_integers(b)


def _sign_changes(b: list[int]) -> int:
    signs = [x > 0 for x in b if x != 0]
    return sum(s != t for s, t in zip(signs, signs[1:]))


def _halves(b: list[int]) -> tuple[list[int], list[int]]:
    """de Casteljau at 1/2 in integers: both halves scaled by the same 2^n."""
    n = len(b) - 1
    w = list(b)
    left, right = [w[0] << n], [w[n] << n]
    for r in range(1, n + 1):
        for k in range(n - r + 1):
            w[k] = w[k] + w[k + 1]
        left.append(w[0] << (n - r))
        right.append(w[n - r] << (n - r))
    return left, right[::-1]


def _isolate(b: list[int]) -> list[tuple[Fraction, Fraction]]:
    """Disjoint intervals of [0, 1], each holding exactly one root of the square-free
    polynomial with integer Bernstein coefficients b; degenerate intervals are exact
    roots. Descartes: 0 sign changes -> no root in the open interval, 1 -> one root."""
    found = []
    if b[0] == 0:
        found.append((Fraction(0), Fraction(0)))
    if b[-1] == 0:
        found.append((Fraction(1), Fraction(1)))
    pending = [(b, Fraction(0), Fraction(1))]
    while pending:
        c, a, w = pending.pop()
        changes = _sign_changes(c)
        if changes == 0:
            continue
        if changes == 1 and c[0] != 0 and c[-1] != 0:
            found.append((a, a + w))
            continue
        left, right = _halves(c)
        middle = a + w / 2
        if left[-1] == 0:
            found.append((middle, middle))
        pending.append((left, a, w / 2))
        pending.append((right, middle, w / 2))
    return sorted(found)


def _horner(coeffs: list[mpmath.mpf], x: mpmath.mpf) -> tuple[mpmath.mpf, mpmath.mpf]:
    """p(x) and p'(x), coefficients highest first."""
    value, slope = coeffs[0], mpmath.mpf(0)
    for c in coeffs[1:]:
        slope = slope * x + value
        value = value * x + c
    return value, slope


def _polish(p: list[int], a: Fraction, b: Fraction) -> mpmath.mpf:
    """The root of p in [a, b] (p(a), p(b) of opposite signs) by Newton steps kept inside
    a shrinking bracket, at the working precision."""
    if a == b:
        return mpmath.mpf(a.numerator) / a.denominator
    coeffs = [mpmath.mpf(v) for v in reversed(p)]  # highest first, for Horner
    lo, hi = mpmath.mpf(a.numerator) / a.denominator, mpmath.mpf(b.numerator) / b.denominator
    sign_lo = mpmath.sign(_horner(coeffs, lo)[0])
    x = (lo + hi) / 2
    eps = mpmath.mpf(2) ** (-mpmath.mp.prec + 8)
    for _ in range(400):
        fx, dfx = _horner(coeffs, x)
        if fx == 0:
            return x
        if mpmath.sign(fx) == sign_lo:
            lo = x
        else:
            hi = x
        step = fx / dfx if dfx else mpmath.inf
        candidate = x - step
        if not lo < candidate < hi:
            candidate = (lo + hi) / 2
        if abs(candidate - x) <= eps * max(1, abs(x)) or hi - lo <= eps:
            return candidate
        x = candidate
    raise ArithmeticError("oracle: Newton polish did not converge")  # a bracket halves at worst


def real_roots(coeffs, lo=0.0, hi=1.0) -> list[Root]:
    """The distinct real roots in [lo, hi] of f(x) = sum_k c_k B_k^n((x - lo)/(hi - lo)),
    ascending, to DIGITS digits, with multiplicities. ``coeffs`` are doubles (taken
    exactly) or Fractions. Raises ValueError for the zero polynomial."""
    power = _trim(bernstein_to_power(coeffs))
    if power == [0]:
        raise ValueError("oracle: the zero polynomial has every number as a root")
    found = []
    # Integer coefficients reach about 53 + 3n bits; 40 guard digits keep Horner's
    # cancellation on [0, 1] far below the 50 digits reported.
    with mpmath.workdps(DIGITS + 40 + len(power)):
        for factor, multiplicity in square_free_factors(power):
            ints = _as_integers(factor)
            for a, b in _isolate(_power_to_bernstein_integers(ints)):
                found.append((_polish(ints, a, b), multiplicity))
        span = mpmath.mpf(float(hi)) - mpmath.mpf(float(lo))
        roots = [Root(+(mpmath.mpf(float(lo)) + span * t), m) for t, m in sorted(found)]
    with mpmath.workdps(DIGITS):
        return [Root(+r.x, r.multiplicity) for r in roots]


def evaluate(coeffs, x, lo=0.0, hi=1.0) -> mpmath.mpf:
    """f(x) at DIGITS digits, for checking values the kernel reports."""
    with mpmath.workdps(DIGITS):
        lo_, hi_ = mpmath.mpf(float(lo)), mpmath.mpf(float(hi))
        t = (mpmath.mpf(x) - lo_) / (hi_ - lo_)
        c = exact(coeffs)
        n = len(c) - 1
        return mpmath.fsum(mpmath.mpf(v.numerator) / v.denominator * comb(n, k) * t**k * (1 - t) ** (n - k)
                           for k, v in enumerate(c))
