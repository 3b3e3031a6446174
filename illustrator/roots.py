"""Real roots of polynomials in Bernstein form, by Bezier clipping."""

from __future__ import annotations

import numpy as np

from . import _kernel

# Default root tolerance, as a fraction of the interval length: two clipping steps past
# the 1e-12 we promise, which quadratic convergence makes nearly free.
DEFAULT_RELATIVE_TOLERANCE = 1e-13


def roots(coeffs, lo: float = 0.0, hi: float = 1.0, tol: float | None = None,
          smallest: bool = False) -> np.ndarray:
    """All real roots in [lo, hi] of f(x) = sum_k c_k B_k^n((x - lo) / (hi - lo)), ascending.

    ``coeffs`` are the n + 1 Bernstein coefficients on [lo, hi] (degree n up to
    ``illustrator.MAX_DEGREE``). ``tol`` is the absolute accuracy wanted in x; the
    default is ``1e-13 * (hi - lo)``. With ``smallest=True`` only the smallest root is
    returned (an array of zero or one element), which is cheaper.

    The roots are those of exactly the polynomial the coefficients give. Simple roots are
    accurate to ``tol``. Where the polynomial stays within rounding noise of zero,
    double-double arithmetic decides its sign: a double root then appears as the one or
    two real roots the rounded coefficients really have, each within about sqrt(eps) of
    the exact double root, and a polynomial that touches zero without crossing it reports
    its touching point.

    Raises ``InvalidInputError`` (a ``ValueError``) for NaN or infinite coefficients, an
    empty interval or a non-positive ``tol``; ``ZeroPolynomialError`` when every
    coefficient is zero; ``DegreeTooHighError`` above the kernel's degree limit;
    ``IterationCapError`` if the iteration cap ends the search (not seen in practice).
    """
    c = np.ascontiguousarray(coeffs, dtype=np.float64)
    if c.ndim != 1 or c.size == 0:
        raise _kernel.InvalidInputError("roots: coeffs must be a non-empty 1-D sequence")
    lo, hi = float(lo), float(hi)
    if tol is None:
        tol = DEFAULT_RELATIVE_TOLERANCE * (hi - lo) if hi > lo else 1.0
    found, counts, _ = roots_batch(c[None, :], lo, hi, tol, smallest)
    return found[0, : counts[0]].copy()


def roots_batch(coeffs, lo=0.0, hi=1.0, tol=None, smallest: bool = False,
                max_iterations: int | None = None):
    """Roots of many polynomials of one degree at once, on all cores.

    ``coeffs`` has shape (m, n + 1); ``lo``, ``hi`` and ``tol`` are scalars or arrays of
    length m. Returns ``(roots, counts, iterations)``: roots of shape (m, n) padded with
    NaN, the number of roots of each polynomial, and the clipping steps each took.
    """
    c = np.ascontiguousarray(coeffs, dtype=np.float64)
    if c.ndim != 2:
        raise _kernel.InvalidInputError("roots_batch: coeffs must have shape (m, n + 1)")
    m = c.shape[0]
    lo_a = np.ascontiguousarray(np.broadcast_to(np.asarray(lo, dtype=np.float64), (m,)))
    hi_a = np.ascontiguousarray(np.broadcast_to(np.asarray(hi, dtype=np.float64), (m,)))
    if tol is None:
        tol = DEFAULT_RELATIVE_TOLERANCE * (hi_a - lo_a)
    tol_a = np.ascontiguousarray(np.broadcast_to(np.asarray(tol, dtype=np.float64), (m,)))
    cap = _kernel.DEFAULT_MAX_ITERATIONS if max_iterations is None else int(max_iterations)
    return _kernel.roots_batch(c, lo_a, hi_a, tol_a, bool(smallest), cap)
