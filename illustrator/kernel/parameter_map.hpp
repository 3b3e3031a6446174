// How a piece's parameter s in [0, 1] maps onto its owner's interval [lo, hi]
// (illustrator/scene.py, ParameterMap): linearly along knot spans and lines, by the
// stereographic half-angle map along exact circle arcs, by a logarithm along hyperbolas.
#pragma once

#include <cmath>

namespace illustrator {

enum class MapKind : int { linear = 0, half_angle = 1, logarithmic = 2 };

// atan(x) as a half-angle piece's to_owner needs it: x = k (2s - 1) with k = tan(h / 2)
// and h at most an eighth of a turn (a piece spans at most a quarter), so on the piece
// |x| <= tan(pi / 8). There atan(x) = x P(x^2), P of degree 10 fitted to atan(x) / x by
// least squares on 400 Chebyshev nodes of [0, (1.01 tan(pi / 8))^2] in 60-digit
// arithmetic (mpmath), in half of libm's instructions, and a sphere's hit takes two.
// Past the range (a root on a patch's extension), libm's.
// Evaluated as x + x y T(y), T = c1 + c2 y + ... + c10 y^9 by Estrin's scheme (pairs of
// terms, joined by y^2, y^4, y^8): a chain of 5 dependent multiply-adds instead of
// Horner's 10, whose latency held a tenth of a sphere's hit time (8.2 against 9.1 ms
// for 75,600 hits on one core, best of 6 alternating processes); the leading 1 is added
// once, last, as x itself, which keeps the error at 1.2 ulp against mpmath on 120,000
// points of the range (Horner's: 1.7; libm: 0.6).
constexpr double kPieceAtanReach = 0.41835;  // just under 1.01 tan(pi / 8), the fit's end
inline double piece_atan(double x) {
  if (!(std::fabs(x) <= kPieceAtanReach)) return std::atan(x);
  constexpr double c[] = {1.0,  // the x term's: added as x itself
                          -0.33333333333327625,
                          0.19999999998683848,
                          -0.14285714167120198,
                          0.11111105615536308,
                          -0.09090759931885464,
                          0.07689768380687602,
                          -0.06638627953542642,
                          0.05679964764532658,
                          -0.04323906489979213,
                          0.02084080763210125};
  const double y = x * x, y2 = y * y, y4 = y2 * y2, y8 = y4 * y4;
  const double a0 = c[1] + c[2] * y, a1 = c[3] + c[4] * y, a2 = c[5] + c[6] * y, a3 = c[7] + c[8] * y,
               a4 = c[9] + c[10] * y;
  const double tail = ((a0 + a1 * y2) + (a2 + a3 * y2) * y4) + a4 * y8;
  return x + (x * y) * tail;
}

struct ParameterMap {
  double lo = 0.0, hi = 1.0;
  MapKind kind = MapKind::linear;
  // Of a half-angle piece, set by the constructor (per point they were a tan, and a cos
  // and sin for to_piece_of_angle): its middle m, k = tan(h / 2) with h its half width,
  // 1 / k, cos m and sin m.
  double m = 0.5, k = 1.0, inv_k = 1.0, cos_m = 1.0, sin_m = 0.0;

  ParameterMap() = default;
  ParameterMap(double lo_, double hi_, MapKind kind_) : lo(lo_), hi(hi_), kind(kind_) {
    if (kind != MapKind::half_angle) return;
    m = 0.5 * (lo + hi);
    k = std::tan(0.25 * (hi - lo));
    inv_k = 1.0 / k;
    cos_m = std::cos(m);
    sin_m = std::sin(m);
  }

  // Owner parameter of s, and its derivative d(owner)/ds.
  double to_owner(double s) const {
    switch (kind) {
      case MapKind::half_angle:
        return m + 2.0 * piece_atan(k * (2.0 * s - 1.0));
      case MapKind::logarithmic: {
        const double a = std::exp(lo), b = std::exp(hi);
        return std::log(a + (b - a) * s);
      }
      case MapKind::linear: break;
    }
    return lo + (hi - lo) * s;
  }

  // Piece parameter s of owner parameter x (the inverse of to_owner).
  double to_piece(double x) const {
    switch (kind) {
      case MapKind::half_angle:
        return 0.5 * (std::tan(0.5 * (x - m)) / k + 1.0);
      case MapKind::logarithmic: {
        const double a = std::exp(lo), b = std::exp(hi);
        return (std::exp(x) - a) / (b - a);
      }
      case MapKind::linear: break;
    }
    return (x - lo) / (hi - lo);
  }

  // Piece parameter of the angle of the vector (c, s) of length r (an owner parameter
  // that is an angle). Along a half-angle piece, tan((x - m) / 2) is the vector turned
  // by -m, (c', s'), as s' / (r + c'): no trigonometry per point. A piece spans at most
  // a quarter turn, so on it c' >= r cos(pi / 4) and r + c' never cancels.
  double to_piece_of_angle(double c, double s, double r) const {
    // A zero vector is a pole of the parametrisation (the sphere's, the cone's apex),
    // where every angle names the same point: every piece holds it.
    if (c == 0.0 && s == 0.0) return 0.5;
    if (kind == MapKind::half_angle) {
      const double ct = c * cos_m + s * sin_m, st = s * cos_m - c * sin_m;
      return 0.5 * (st / (r + ct) * inv_k + 1.0);
    }
    // A linear piece over an angle: the turn of it nearest the piece's middle.
    const double middle = 0.5 * (lo + hi);
    double x = std::atan2(s, c);
    x += 2.0 * M_PI * std::nearbyint((middle - x) / (2.0 * M_PI));
    return to_piece(x);
  }

  double derivative(double s) const {
    switch (kind) {
      case MapKind::half_angle: {
        // d/ds [m + 2 atan(k (2s - 1))] = 4 k / (1 + k^2 (2s - 1)^2)
        const double x = k * (2.0 * s - 1.0);
        return 4.0 * k / (1.0 + x * x);
      }
      case MapKind::logarithmic: {
        const double a = std::exp(lo), b = std::exp(hi);
        return (b - a) / (a + (b - a) * s);
      }
      case MapKind::linear: break;
    }
    return hi - lo;
  }
};

}  // namespace illustrator
