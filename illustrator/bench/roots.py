"""The roots suites: our clipping solver against numpy.roots and the oracle, and the
solver's time and error across tolerances.

Errors are in units of the interval length, against the oracle's distinct real roots;
a polynomial for which a method reports a different number of roots counts as a
mismatch and not in max_error.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb

import mpmath
import numpy as np

import illustrator
from illustrator.bench import oracles
from illustrator.bench.polynomials import Polynomial, clustered, double_root, random_set, wilkinson
from illustrator.bench.records import Record
from illustrator.bench.timing import median_us

RANDOM_DEGREES = (3, 5, 10, 20, 36)
# numpy.roots returns complex roots; those with |imag| below this (relative to the
# interval) count as real. Looser would merge complex pairs, tighter would drop the
# double roots numpy splits into a complex pair.
NUMPY_REAL_THRESHOLD = 1e-8
SWEEP_TOLERANCES = tuple(10.0**-k for k in range(4, 15, 2))
SWEEP_DEGREE = 10


@dataclass(frozen=True)
class Size:
    """How much work one run does."""

    polynomials: int  # per random case
    repeats: int      # timing repeats; the median is reported


QUICK = Size(polynomials=8, repeats=3)
FULL = Size(polynomials=60, repeats=7)


def cases(size: Size) -> list[tuple[str, list[Polynomial]]]:
    random_cases = [(f"random degree {d}", random_set(100 + d, size.polynomials, [d]))
                    for d in RANDOM_DEGREES]
    return random_cases + [
        ("wilkinson 20", [wilkinson(20)]),
        ("double root", [double_root()]),
        ("clustered 1e-4", [clustered(spacing=1e-4)]),
    ]


def numpy_roots(p: Polynomial) -> np.ndarray:
    """Real roots in [lo, hi] by numpy.roots of the power form in t, converted in double."""
    n = p.degree
    power = np.zeros(n + 1)  # power[j]: coefficient of t^j
    for k, c in enumerate(p.coeffs):
        for j in range(k, n + 1):
            power[j] += c * comb(n, k) * comb(n - k, j - k) * (-1) ** (j - k)
    found = np.roots(power[::-1])
    t = np.sort(found[np.abs(found.imag) <= NUMPY_REAL_THRESHOLD].real)
    t = t[(t >= 0) & (t <= 1)]
    return p.lo + (p.hi - p.lo) * t


def compare(found: list[np.ndarray], expected: list[list[mpmath.mpf]],
            polys) -> tuple[float | None, int]:
    """(max error in units of the interval length, number of count mismatches); the
    error is None when no polynomial got the right number of roots."""
    worst, mismatches = None, 0
    for xs, exact, p in zip(found, expected, polys):
        if len(xs) != len(exact):
            mismatches += 1
            continue
        errors = [float(abs(x - e)) / (p.hi - p.lo) for x, e in zip(xs, exact)]
        worst = max([0.0 if worst is None else worst, *errors])
    return worst, mismatches


def _stack(polys):
    return (np.array([p.coeffs for p in polys]), np.array([p.lo for p in polys]),
            np.array([p.hi for p in polys]))


def clip_batch(polys, tol=None):
    coeffs, lo, hi = _stack(polys)
    if tol is not None:
        tol = tol * (hi - lo)
    found, counts, iterations = illustrator.roots_batch(coeffs, lo, hi, tol)
    return [found[i, : counts[i]] for i in range(len(polys))], iterations


def roots_suite(size: Size) -> list[Record]:
    records = []
    for name, polys in cases(size):
        items = len(polys)
        oracle_time = median_us(
            lambda: [oracles.real_roots(p.coeffs, p.lo, p.hi) for p in polys], items, 1)
        expected = [[r.x for r in oracles.real_roots(p.coeffs, p.lo, p.hi)] for p in polys]
        degree = polys[0].degree

        found, iterations = clip_batch(polys)
        error, bad = compare(found, expected, polys)
        records.append(Record("roots", name, "clip batch", degree,
                              median_us(lambda: clip_batch(polys), items, size.repeats),
                              error, float(np.mean(iterations)), bad))

        single = [illustrator.roots(p.coeffs, p.lo, p.hi) for p in polys]
        error, bad = compare(single, expected, polys)
        records.append(Record("roots", name, "clip single", degree, median_us(
            lambda: [illustrator.roots(p.coeffs, p.lo, p.hi) for p in polys], items, size.repeats),
            error, float(np.mean(iterations)), bad))

        by_numpy = [numpy_roots(p) for p in polys]
        error, bad = compare(by_numpy, expected, polys)
        records.append(Record("roots", name, "numpy.roots", degree, median_us(
            lambda: [numpy_roots(p) for p in polys], items, size.repeats), error, None, bad))

        records.append(Record("roots", name, "mpmath oracle", degree, oracle_time, None, None))
    return records


def sweep_suite(size: Size) -> list[Record]:
    polys = random_set(200, size.polynomials, [SWEEP_DEGREE])
    expected = [[r.x for r in oracles.real_roots(p.coeffs, p.lo, p.hi)] for p in polys]
    records = []
    for tol in SWEEP_TOLERANCES:
        found, iterations = clip_batch(polys, tol)
        error, bad = compare(found, expected, polys)
        records.append(Record("sweep", f"tol {tol:.0e}", "clip batch", SWEEP_DEGREE,
                              median_us(lambda: clip_batch(polys, tol), len(polys), size.repeats),
                              error, float(np.mean(iterations)), bad))
    return records
