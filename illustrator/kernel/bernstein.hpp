// Polynomials in Bernstein form on [0, 1]: f(t) = sum_k c_k B_k^n(t),
// B_k^n(t) = C(n,k) t^k (1-t)^(n-k). Coefficient arrays hold n + 1 values; every
// routine works in place on caller-owned arrays, so the clipping loops never allocate.
// The arithmetic type is a template parameter: double for the main loops, DoubleDouble
// where rounding noise must be resolved (double_double.hpp).
#pragma once

#include <cmath>
#include <type_traits>

namespace illustrator {

// Work arrays are fixed-size; degree 64 covers the largest functions we form
// (a bicubic patch seen in perspective gives 8x8 silhouettes; 36 is the promised root
// degree; 24 the promised curve degree).
constexpr int kMaxDegree = 64;

// de Casteljau evaluation at t: each step is a convex combination for t in [0, 1], so
// the rounding error stays within n * eps of the sum of |c_k| B_k (Farouki & Rajan 1987).
template <class Real>
Real bernstein_eval(const Real* c, int n, Real t) {
  Real w[kMaxDegree + 1];
  for (int k = 0; k <= n; ++k) w[k] = c[k];
  const Real s = Real(1.0) - t;
  for (int r = 1; r <= n; ++r)
    for (int k = 0; k <= n - r; ++k) w[k] = s * w[k] + t * w[k + 1];
  return w[0];
}

// Split at t into the pieces on [0, t] and [t, 1], each reparametrised to [0, 1].
// left and right may not alias c.
template <class Real>
void bernstein_split(const Real* c, int n, Real t, Real* left, Real* right) {
  Real w[kMaxDegree + 1];
  for (int k = 0; k <= n; ++k) w[k] = c[k];
  const Real s = Real(1.0) - t;
  left[0] = w[0];
  right[n] = w[n];
  for (int r = 1; r <= n; ++r) {
    for (int k = 0; k <= n - r; ++k) w[k] = s * w[k] + t * w[k + 1];
    left[r] = w[0];
    right[n - r] = w[n - r];
  }
}

// num / den rounded once in double; for double-double one Newton step restores the
// full precision of the quotient (the rest of the arithmetic is exact enough).
template <class Real>
Real quotient(Real num, Real den) {
  Real q = Real(double(num) / double(den));
  if constexpr (!std::is_same_v<Real, double>) q = q + (num - q * den) * Real(1.0 / double(den));
  return q;
}

// Coefficients of f on [a, b] (0 <= a < b <= 1), reparametrised to [0, 1]: two splits.
// The second split parameter is a ratio whose denominator is the larger of b and 1 - a,
// so it never divides by a tiny number.
template <class Real>
void bernstein_restrict(const Real* c, int n, Real a, Real b, Real* out) {
  Real left[kMaxDegree + 1], right[kMaxDegree + 1];
  const Real one(1.0);
  if (double(b) >= double(one - a)) {
    bernstein_split(c, n, b, left, right);  // left = f on [0, b]
    if (double(a) == 0.0) {
      for (int k = 0; k <= n; ++k) out[k] = left[k];
      return;
    }
    bernstein_split(left, n, quotient(a, b), right, out);
  } else {
    bernstein_split(c, n, a, left, right);  // right = f on [a, 1]
    if (double(b) == 1.0) {
      for (int k = 0; k <= n; ++k) out[k] = right[k];
      return;
    }
    bernstein_split(right, n, quotient(b - a, one - a), out, left);
  }
}

// f' in Bernstein form of degree n - 1: n (c_{k+1} - c_k).
template <class Real>
void bernstein_derivative(const Real* c, int n, Real* out) {
  for (int k = 0; k < n; ++k) out[k] = Real(double(n)) * (c[k + 1] - c[k]);
}

// f'(t): the derivative's coefficients evaluated by de Casteljau; 0 for a constant.
template <class Real>
Real bernstein_slope(const Real* c, int n, Real t) {
  if (n == 0) return Real(0.0);
  Real d[kMaxDegree];
  bernstein_derivative(c, n, d);
  return bernstein_eval(d, n - 1, t);
}

// The same polynomial as degree n + 1: c'_k = (k/(n+1)) c_{k-1} + (1 - k/(n+1)) c_k.
template <class Real>
void bernstein_elevate(const Real* c, int n, Real* out) {
  out[0] = c[0];
  out[n + 1] = c[n];
  for (int k = 1; k <= n; ++k) {
    const double a = double(k) / double(n + 1);
    out[k] = Real(a) * c[k - 1] + Real(1.0 - a) * c[k];
  }
}

// Binomial coefficient as a double: exact while it fits in 53 bits (every k for n <= 56),
// beyond that within a few ulps, which is the accuracy of the product anyway.
inline double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  if (k > n - k) k = n - k;
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * double(n - k + i) / double(i);
  return r;
}

// Product f g of degrees m and n in Bernstein form of degree m + n:
// (fg)_k = sum_{i+j=k} C(m,i) C(n,j) / C(m+n,k) f_i g_j.
template <class Real>
void bernstein_product(const Real* f, int m, const Real* g, int n, Real* out) {
  for (int k = 0; k <= m + n; ++k) out[k] = Real(0.0);
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= n; ++j)
      out[i + j] = out[i + j] +
                   Real(binomial(m, i) * binomial(n, j) / binomial(m + n, i + j)) * f[i] * g[j];
}

}  // namespace illustrator
