"""Bernstein-form polynomials on [0, 1]: the vocabulary every clipping step is written in.

Coefficients are 1-D float arrays c_0..c_n of f(t) = sum_k c_k C(n,k) t^k (1-t)^(n-k).
"""

from __future__ import annotations

import math

import numpy as np

from . import _kernel


def _coeffs(c) -> np.ndarray:
    return np.ascontiguousarray(c, dtype=np.float64).reshape(-1)


def evaluate(coeffs, t) -> np.ndarray:
    """f(t) by de Casteljau's algorithm (stable for t in [0, 1]); t scalar or array."""
    ts = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=np.float64)).reshape(-1))
    values = _kernel.evaluate(_coeffs(coeffs), ts)
    return values.reshape(np.shape(t))


def split(coeffs, t: float) -> tuple[np.ndarray, np.ndarray]:
    """The pieces of f on [0, t] and [t, 1], each reparametrised to [0, 1]."""
    return _kernel.split(_coeffs(coeffs), float(t))


def restrict(coeffs, a: float, b: float) -> np.ndarray:
    """The coefficients of f on [a, b], reparametrised to [0, 1]."""
    return _kernel.restrict(_coeffs(coeffs), float(a), float(b))


def derivative(coeffs) -> np.ndarray:
    """f' as a Bernstein polynomial of degree n - 1 (a zero constant for n = 0)."""
    return _kernel.derivative(_coeffs(coeffs))


def elevate(coeffs) -> np.ndarray:
    """The same polynomial written with degree n + 1."""
    return _kernel.elevate(_coeffs(coeffs))


def basis(degree: int, s) -> np.ndarray:
    """(len(s), degree + 1) Bernstein basis values B_i^degree(s); each term is a product of
    positive factors, so the values are accurate to rounding on [0, 1]."""
    s = np.asarray(s, dtype=np.float64)[:, None]
    k = np.arange(degree + 1)[None, :]
    binom = np.array([math.comb(degree, i) for i in range(degree + 1)], dtype=np.float64)
    return binom * s**k * (1.0 - s) ** (degree - k)


def product(f, g) -> np.ndarray:
    """f g as a Bernstein polynomial of degree m + n."""
    return _kernel.product(_coeffs(f), _coeffs(g))
