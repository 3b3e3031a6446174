"""The Bernstein-form basics against exact rational arithmetic and their identities."""

from fractions import Fraction

import numpy as np
import pytest

from illustrator import bernstein
from illustrator.bench import oracles
from illustrator.bench.polynomials import bernstein_product

EPS = np.finfo(float).eps
# de Casteljau's error is below n eps sum |c_k| B_k (Farouki & Rajan); a split or a
# restriction is two or three such evaluations deep, and the product sums m + n terms.
ROUNDING_FACTOR = 4

DEGREES = [1, 2, 3, 7, 15, 36]


def sample(degree, seed=0):
    return np.random.default_rng(seed + degree).standard_normal(degree + 1)


def exact_value(c, t) -> float:
    return float(oracles.evaluate(c, t))


def bound(c, n=None):
    n = len(c) - 1 if n is None else n
    return ROUNDING_FACTOR * max(n, 1) * EPS * np.abs(c).sum()


@pytest.mark.parametrize("degree", DEGREES)
def test_evaluate_matches_exact(degree):
    c = sample(degree)
    t = np.linspace(0, 1, 17)
    values = bernstein.evaluate(c, t)
    assert values.shape == t.shape
    for ti, v in zip(t, values):
        assert abs(v - exact_value(c, ti)) <= bound(c)


@pytest.mark.parametrize("degree", DEGREES)
@pytest.mark.parametrize("at", [0.5, 0.25, 0.9])
def test_split_pieces_reproduce_the_halves(degree, at):
    c = sample(degree)
    left, right = bernstein.split(c, at)
    for s in np.linspace(0, 1, 9):
        assert abs(bernstein.evaluate(left, s) - exact_value(c, at * s)) <= bound(c)
        assert abs(bernstein.evaluate(right, s) - exact_value(c, at + (1 - at) * s)) <= bound(c)


@pytest.mark.parametrize("degree", DEGREES)
@pytest.mark.parametrize("a, b", [(0.0, 0.3), (0.2, 0.7), (0.6, 1.0), (0.4, 0.4000001)])
def test_restrict_is_evaluation_at_affine_parameter(degree, a, b):
    c = sample(degree)
    r = bernstein.restrict(c, a, b)
    for s in np.linspace(0, 1, 9):
        assert abs(bernstein.evaluate(r, s) - exact_value(c, a + (b - a) * s)) <= bound(c)


@pytest.mark.parametrize("degree", [0, *DEGREES])
def test_derivative_is_exact_difference(degree):
    c = sample(degree)
    d = bernstein.derivative(c)
    exact = [Fraction(0)] if degree == 0 else [
        degree * (Fraction(c[k + 1]) - Fraction(c[k])) for k in range(degree)]
    for v, e in zip(d, exact):
        assert abs(Fraction(v) - e) <= abs(e) * Fraction(EPS)


@pytest.mark.parametrize("degree", DEGREES)
def test_elevate_keeps_the_polynomial(degree):
    c = sample(degree)
    e = bernstein.elevate(c)
    n = degree
    exact = [Fraction(k, n + 1) * Fraction(c[k - 1] if k else 0)
             + Fraction(n + 1 - k, n + 1) * Fraction(c[k] if k <= n else 0) for k in range(n + 2)]
    for v, x in zip(e, exact):
        assert abs(Fraction(v) - x) <= 2 * Fraction(EPS) * Fraction(float(np.abs(c).max()))
    for t in np.linspace(0, 1, 9):
        assert abs(bernstein.evaluate(e, t) - bernstein.evaluate(c, t)) <= bound(c)


@pytest.mark.parametrize("m, n", [(1, 1), (2, 3), (5, 7), (10, 20), (30, 34)])
def test_product_matches_exact_product(m, n):
    f, g = sample(m, 1), sample(n, 2)
    product = bernstein.product(f, g)
    exact = bernstein_product([Fraction(v) for v in f], [Fraction(v) for v in g])
    scale = np.abs(f).max() * np.abs(g).max()
    for v, x in zip(product, exact):
        assert abs(v - float(x)) <= bound(np.ones(m + n + 1)) * scale
    for t in np.linspace(0, 1, 9):
        expected = exact_value(f, t) * exact_value(g, t)
        assert abs(bernstein.evaluate(product, t) - expected) <= bound(product) + bound(f) * bound(g) \
            + bound(f) * abs(exact_value(g, t)) + bound(g) * abs(exact_value(f, t))


def test_product_of_basis_functions():
    # B_0^1 B_1^1 = (1 - t) t = B_1^2 / 2: the weight C(1,0) C(1,1) / C(2,1).
    assert bernstein.product([1.0, 0.0], [0.0, 1.0]).tolist() == [0.0, 0.5, 0.0]
