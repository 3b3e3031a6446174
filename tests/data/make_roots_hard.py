"""Writes roots_hard.json: the hard root cases, with expected roots from the oracle.

Run from the repository root after changing a case: python tests/data/make_roots_hard.py
Expected roots are the oracle's distinct real roots of the given (rounded) coefficients,
plus the touching points of f (see touch_points); roots closer together than
MERGE_DISTANCE are listed once, as the solver reports roots that its tolerance cannot
separate once.
"""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import mpmath
import numpy as np

from illustrator.bench import oracles
from illustrator.bench.polynomials import clustered, double_root, from_factors, rounded, wilkinson

MERGE_DISTANCE = 1e-13  # the solver's default tolerance on [0, 1]
SIMPLE = 1e-12          # simple roots: ROOT_TOLERANCE of the random tests
DOUBLE = 1e-7           # a rounded double root: about sqrt(eps)
TRIPLE = 2e-5           # a rounded triple root: about eps^(1/3)


# The solver's noise band, kNoiseFactor n eps max|c_k| (roots.hpp): where f stays inside
# it, double precision cannot see its sign and double-double decides.
NOISE_FACTOR = 8


def touch_points(coeffs, lo, hi) -> list[mpmath.mpf]:
    """Extrema of f in [lo, hi] where f turns back without crossing zero (a minimum
    above zero or a maximum below it) within the solver's noise band: there f touches
    zero as far as its coefficients can tell, and the solver reports the touching point
    (documented behaviour)."""
    c = oracles.exact(coeffs)
    n = len(c) - 1
    if n < 2:
        return []
    band = NOISE_FACTOR * n * np.finfo(float).eps * float(max(abs(v) for v in c))
    slope = [n * (c[k + 1] - c[k]) for k in range(n)]
    bend = [(n - 1) * (slope[k + 1] - slope[k]) for k in range(n - 1)]
    if not any(slope):
        return []
    touches = []
    for r in oracles.real_roots(slope, lo, hi):
        value = oracles.evaluate(coeffs, r.x, lo, hi)
        if 0 < abs(value) <= band and value * oracles.evaluate(bend, r.x, lo, hi) > 0:
            touches.append(r.x)
    return touches


def in_one_noise_stretch(coeffs, lo, hi, a, b, samples=64) -> bool:
    """Whether |f| stays inside the noise band between a and b (sampled): the solver
    then resolves the stretch as one and reports its real roots, not a touch."""
    c = oracles.exact(coeffs)
    band = NOISE_FACTOR * (len(c) - 1) * np.finfo(float).eps * float(max(abs(v) for v in c))
    return all(abs(oracles.evaluate(coeffs, a + (b - a) * k / samples, lo, hi)) <= band
               for k in range(samples + 1))


def oracle_roots(coeffs, lo, hi) -> list[str]:
    real = [r.x for r in oracles.real_roots(coeffs, lo, hi)]
    touches = [t for t in touch_points(coeffs, lo, hi)
               if not any(in_one_noise_stretch(coeffs, lo, hi, t, x) for x in real)]
    groups: list[list[mpmath.mpf]] = []
    for x in sorted(real + touches):
        if groups and x - groups[-1][-1] <= MERGE_DISTANCE * (hi - lo):
            groups[-1].append(x)
        else:
            groups.append([x])
    with mpmath.workdps(oracles.DIGITS):
        return [mpmath.nstr(mpmath.fsum(g) / len(g), 25) for g in groups]


def case(name, note, coeffs, tol, lo=0.0, hi=1.0, expected=None):
    coeffs = rounded(coeffs)
    return {
        "name": name,
        "note": note,
        "coeffs": list(coeffs),
        "lo": lo,
        "hi": hi,
        "roots": oracle_roots(coeffs, lo, hi) if expected is None else expected,
        "tol": tol,
        "expected_from": "oracle" if expected is None else "hand",
    }


def cases() -> list[dict]:
    third = Fraction(1, 3)
    rng = np.random.default_rng(36)
    return [
        case("double root exact", "(1 - 2t)^2: an exact double root, reported once",
             [1, -1, 1], DOUBLE),
        case("double root rounded", "double root at 1/3 with a simple root at 3/4; the "
             "rounded coefficients keep it double", double_root().coeffs, DOUBLE),
        case("double root rounded splits", "double root at 1/3 times (t-2)(t-3): rounding "
             "splits it into two real roots 1e-17 apart, one reported",
             from_factors([third, third, 2, 3]), DOUBLE),
        case("double root at 0.1", "double root at 1/10 with 0.6 and 0.9, rounded: two "
             "simple real roots 1.1e-9 apart remain, each found to 1e-12",
             from_factors([Fraction(1, 10)] * 2 + [Fraction(6, 10), Fraction(9, 10)]), SIMPLE),
        case("triple root exact", "(t - 1/4)^3 (t - 3/4), exact coefficients",
             from_factors([Fraction(1, 4)] * 3 + [Fraction(3, 4)]), TRIPLE),
        case("triple root rounded to one", "(t - 1/3)^3 (t - 3/4) rounded: one simple real "
             "root 1.5e-6 from 1/3 remains (the pair went complex; f also has a positive "
             "minimum inside its noise band there, which is not a separate touch)",
             from_factors([third] * 3 + [Fraction(3, 4)]), SIMPLE),
        case("triple root 0.3 rounded", "(t - 3/10)^3 (t - 1/10)(t - 9/10) rounded",
             from_factors([Fraction(3, 10)] * 3 + [Fraction(1, 10), Fraction(9, 10)]), SIMPLE),
        case("wilkinson 20", "roots k/20, k = 1..20: coefficients built exactly and rounded; "
             "compared with the oracle's roots of the rounded coefficients",
             wilkinson(20).coeffs, SIMPLE),
        case("wilkinson 19 ends", "roots k/19, k = 0..19, and 1 again (degree 21): zeros at "
             "both ends", from_factors([Fraction(k, 19) for k in range(20)] + [1]), SIMPLE),
        case("clustered 1e-6", "four roots 1e-6 apart at 1/2, degree 10; rounding leaves two "
             "real roots", clustered().coeffs, SIMPLE),
        case("clustered 1e-4", "four roots 1e-4 apart at 1/2, degree 10",
             clustered(spacing=Fraction(1, 10**4)).coeffs, SIMPLE),
        case("ends", "roots exactly at 0, 3/10 and 1", from_factors([0, Fraction(3, 10), 1]), SIMPLE),
        case("ends double", "double roots at 0 and at 1", from_factors([0, 0, 1, 1]), DOUBLE),
        case("pair 1e-8", "roots 1/2 and 1/2 + 1e-8 (rounded)",
             from_factors([Fraction(1, 2), Fraction(1, 2) + Fraction(1, 10**8)]), SIMPLE),
        case("pair 2^-27 exact", "roots 1/2 and 1/2 + 2^-27 with exact coefficients",
             from_factors([Fraction(1, 2), Fraction(1, 2) + Fraction(1, 2**27)]), SIMPLE),
        case("touch", "(t - 3/8)^2 + tiny: no real root in exact arithmetic, but the "
             "polynomial touches zero within the rounding of its coefficients; the "
             "touching point is reported once (documented behaviour)",
             [9 / 64 + 2**-52, -15 / 64 + 2**-52, 25 / 64 + 2**-52], DOUBLE),
        case("near miss", "(t - 3/8)^2 + 2^-40: far above the noise band, no root and no "
             "touch", [9 / 64 + 2**-40, -15 / 64 + 2**-40, 25 / 64 + 2**-40], DOUBLE),
        case("root just outside 0", "roots -2^-50 and 7/10: f(0) is within rounding noise "
             "but non-zero, no root in [0, 2^-50]", from_factors([Fraction(-1, 2**50), Fraction(7, 10)]),
             SIMPLE),
        case("root just outside 1", "roots 1 + 2^-50 and 1/5", from_factors([1 + Fraction(1, 2**50),
             Fraction(1, 5)]), SIMPLE),
        case("interval", "double root at t = 1/5 (x = -1) and a simple root at t = 1/2 on "
             "[-2, 3], rounded",
             from_factors([Fraction(1, 5), Fraction(1, 5), Fraction(1, 2)]), DOUBLE, lo=-2.0, hi=3.0),
        case("constant", "a non-zero constant has no root", [2.5], SIMPLE, expected=[]),
        case("constant degree 3", "a constant written with degree 3", [-1, -1, -1, -1], SIMPLE,
             expected=[]),
        case("degree 36 random", "degree 36, normal coefficients",
             rng.standard_normal(37), SIMPLE),
        case("degree 36 roots", "degree 36 built from 24 random roots and 6 complex pairs",
             from_factors(rng.uniform(0, 1, 24), [(rng.uniform(0, 1), rng.uniform(0.05, 0.5))
                                                   for _ in range(6)]), SIMPLE),
    ]


if __name__ == "__main__":
    path = Path(__file__).with_name("roots_hard.json")
    path.write_text(json.dumps(cases(), indent=1) + "\n")
    print(f"wrote {path}")
