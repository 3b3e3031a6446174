// Rational tensor-product Bezier patches: X(u, v) = sum P_ij B_i^m(u) B_j^n(v) in
// homogeneous form (w x, w y, w z, w), stored row-major (i along u, then j, then the
// coordinate). Nets of any dimension (4 for patches, 2 for a ray's plane distances) are
// restricted with the same routine, one Bernstein column at a time.
#pragma once

#include <algorithm>
#include <cmath>

#include "bernstein.hpp"

namespace illustrator {

// Patches of degree up to 16 in each direction: the promised 8x8, and the 13x1 helical
// faces of real threaded parts. Work arrays are sized by it.
constexpr int kMaxPatchDegree = 16;
constexpr int kMaxNetPoints = (kMaxPatchDegree + 1) * (kMaxPatchDegree + 1);

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(Vec3 a) { return std::sqrt(dot(a, a)); }

// In-place de Casteljau on a net of `dim`-vectors, (m+1) x (n+1), along one direction.
// Each step works on whole rows (along u) or whole points (along v) at once, with no
// copies: the loops of the clipping inner step.
namespace detail {

// Keep the piece on [0, b] of the direction: descending in-place de Casteljau.
// Element k of the direction starts at p + k * stride and holds `width` doubles.
inline void keep_left(double* p, int deg, std::size_t stride, int width, double b) {
  const double a = 1.0 - b;
  for (int r = 1; r <= deg; ++r)
    for (int k = deg; k >= r; --k) {
      double* hi = p + k * stride;
      const double* lo = hi - stride;
      for (int c = 0; c < width; ++c) hi[c] = a * lo[c] + b * hi[c];
    }
}

// Keep the piece on [t, 1]: ascending in-place de Casteljau.
inline void keep_right(double* p, int deg, std::size_t stride, int width, double t) {
  const double a = 1.0 - t;
  for (int r = 1; r <= deg; ++r)
    for (int k = 0; k <= deg - r; ++k) {
      double* lo = p + k * stride;
      const double* hi = lo + stride;
      for (int c = 0; c < width; ++c) lo[c] = a * lo[c] + t * hi[c];
    }
}

// Restrict one direction to [a, b]: two in-place splits, the second at a ratio whose
// denominator is the larger of b and 1 - a (as bernstein_restrict).
inline void restrict_direction(double* p, int deg, std::size_t stride, int width, double a, double b) {
  if (a == 0.0 && b == 1.0) return;
  if (b >= 1.0 - a) {
    if (b != 1.0) keep_left(p, deg, stride, width, b);
    if (a != 0.0) keep_right(p, deg, stride, width, a / b);
  } else {
    if (a != 0.0) keep_right(p, deg, stride, width, a);
    if (b != 1.0) keep_left(p, deg, stride, width, (b - a) / (1.0 - a));
  }
}

}  // namespace detail

// Restrict a net in place to [u0,u1] x [v0,v1] of its [0,1]^2.
inline void restrict_net_in_place(double* net, int m, int n, int dim, double u0, double u1,
                                  double v0, double v1) {
  const std::size_t row = std::size_t(n + 1) * dim;
  // Along u, the elements are whole rows: one contiguous loop of (n + 1) dim values.
  detail::restrict_direction(net, m, row, int(row), u0, u1);
  if (v0 == 0.0 && v1 == 1.0) return;
  for (int i = 0; i <= m; ++i) detail::restrict_direction(net + i * row, n, dim, dim, v0, v1);
}

inline void restrict_net(const double* net, int m, int n, int dim, double u0, double u1, double v0,
                         double v1, double* out) {
  const int count = (m + 1) * (n + 1) * dim;
  if (out != net) std::copy(net, net + count, out);
  restrict_net_in_place(out, m, n, dim, u0, u1, v0, v1);
}

// Bernstein basis values and derivatives at t, for evaluation by direct summation
// (stable enough for degrees <= 16 at the accuracy a hit needs after clipping, and for
// the contour polynomial's degrees). MaxDegree bounds n: the scratch lives on the stack.
template <int MaxDegree = kMaxPatchDegree>
inline void bernstein_basis(int n, double t, double* b, double* db) {
  // b: de Casteljau-free recurrence B_k^n from B^{n-1}; db from the degree n-1 basis.
  double lower[MaxDegree + 1];
  lower[0] = 1.0;
  for (int d = 1; d < n; ++d) {
    double prev = 0.0;
    for (int k = 0; k < d; ++k) {
      const double v = lower[k];
      lower[k] = prev + (1 - t) * v;
      prev = t * v;
    }
    lower[d] = prev;
  }
  // lower = basis of degree n - 1 (or [1] for n <= 1)
  if (n == 0) {
    b[0] = 1.0;
    db[0] = 0.0;
    return;
  }
  double prev = 0.0;
  for (int k = 0; k < n; ++k) {
    b[k] = prev + (1 - t) * lower[k];
    prev = t * lower[k];
  }
  b[n] = prev;
  for (int k = 0; k <= n; ++k) {
    const double left = k > 0 ? lower[k - 1] : 0.0, right = k < n ? lower[k] : 0.0;
    db[k] = n * (left - right);
  }
}

// Point and first partial derivatives of a rational patch at (u, v), Cartesian.
struct PatchJet {
  Vec3 p, du, dv;
};

namespace detail {

// patch_jet's arithmetic; always inlined so that a caller passing constant degrees gets
// it unrolled (the same operations in the same order: the same numbers).
[[gnu::always_inline]] inline PatchJet patch_jet_body(const double* net, int m, int n, double u, double v) {
  double bu[kMaxPatchDegree + 1], dbu[kMaxPatchDegree + 1];
  double bv[kMaxPatchDegree + 1], dbv[kMaxPatchDegree + 1];
  bernstein_basis(m, u, bu, dbu);
  bernstein_basis(n, v, bv, dbv);
  double h[4] = {0, 0, 0, 0}, hu[4] = {0, 0, 0, 0}, hv[4] = {0, 0, 0, 0};
  for (int i = 0; i <= m; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double* q = net + (i * (n + 1) + j) * 4;
      const double a = bu[i] * bv[j], au = dbu[i] * bv[j], av = bu[i] * dbv[j];
      for (int c = 0; c < 4; ++c) {
        h[c] += a * q[c];
        hu[c] += au * q[c];
        hv[c] += av * q[c];
      }
    }
  }
  // Quotient rule on X = H / w: X' = (H' - X w') / w.
  PatchJet j;
  const double w = h[3];
  j.p = {h[0] / w, h[1] / w, h[2] / w};
  j.du = {(hu[0] - j.p.x * hu[3]) / w, (hu[1] - j.p.y * hu[3]) / w, (hu[2] - j.p.z * hu[3]) / w};
  j.dv = {(hv[0] - j.p.x * hv[3]) / w, (hv[1] - j.p.y * hv[3]) / w, (hv[2] - j.p.z * hv[3]) / w};
  return j;
}

template <int M, int N>
PatchJet patch_jet_of(const double* net, double u, double v) {
  return patch_jet_body(net, M, N, u, v);
}

}  // namespace detail

// The degrees of the analytic surfaces' exact patches (planes 1 x 1, cylinders and cones
// 2 x 1 either way, spheres and tori 2 x 2) and bicubics are evaluated unrolled: the
// loops over a few control points cost more than their arithmetic.
inline PatchJet patch_jet(const double* net, int m, int n, double u, double v) {
  switch (m * (kMaxPatchDegree + 1) + n) {
    case 1 * (kMaxPatchDegree + 1) + 1: return detail::patch_jet_of<1, 1>(net, u, v);
    case 1 * (kMaxPatchDegree + 1) + 2: return detail::patch_jet_of<1, 2>(net, u, v);
    case 2 * (kMaxPatchDegree + 1) + 1: return detail::patch_jet_of<2, 1>(net, u, v);
    case 2 * (kMaxPatchDegree + 1) + 2: return detail::patch_jet_of<2, 2>(net, u, v);
    case 3 * (kMaxPatchDegree + 1) + 3: return detail::patch_jet_of<3, 3>(net, u, v);
    default: return detail::patch_jet_body(net, m, n, u, v);
  }
}

}  // namespace illustrator
