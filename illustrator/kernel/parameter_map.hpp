// How a piece's parameter s in [0, 1] maps onto its owner's interval [lo, hi]
// (illustrator/scene.py, ParameterMap): linearly along knot spans and lines, by the
// stereographic half-angle map along exact circle arcs, by a logarithm along hyperbolas.
#pragma once

#include <cmath>

namespace illustrator {

enum class MapKind : int { linear = 0, half_angle = 1, logarithmic = 2 };

struct ParameterMap {
  double lo = 0.0, hi = 1.0;
  MapKind kind = MapKind::linear;

  // Owner parameter of s, and its derivative d(owner)/ds.
  double to_owner(double s) const {
    switch (kind) {
      case MapKind::half_angle: {
        const double m = 0.5 * (lo + hi), k = std::tan(0.25 * (hi - lo));
        return m + 2.0 * std::atan(k * (2.0 * s - 1.0));
      }
      case MapKind::logarithmic: {
        const double a = std::exp(lo), b = std::exp(hi);
        return std::log(a + (b - a) * s);
      }
      case MapKind::linear: break;
    }
    return lo + (hi - lo) * s;
  }

  double derivative(double s) const {
    switch (kind) {
      case MapKind::half_angle: {
        // d/ds [m + 2 atan(k (2s - 1))] = 4 k / (1 + k^2 (2s - 1)^2)
        const double k = std::tan(0.25 * (hi - lo)), x = k * (2.0 * s - 1.0);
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
