// Fat lines (Sederberg & Nishita 1990; seed section 2.4): the band between two lines
// parallel to a curve piece's chord that holds all its control points, hence the piece.
// Clipping a second curve to that band removes the parameters where it cannot meet the
// first.
#pragma once

#include <cmath>
#include <limits>

#include "bezier_curve.hpp"
#include "hull_clip.hpp"

namespace illustrator {

struct FatLine {
  Point2 normal;     // unit normal of the chord direction
  double offset;     // signed distance of a point q to the chord line: dot(normal, q) + offset
  double d_min, d_max;  // the band, holding every control point of the piece

  double width() const { return d_max - d_min; }
  double distance(Point2 q) const { return dot(normal, q) + offset; }
};

// Fat line of a piece along its chord. When the chord is degenerate (a closed piece, or
// a piece whose ends coincide within `noise`) the line runs from the first control point
// to the farthest one instead, which still bounds the piece tightly across its extent.
inline FatLine fat_line(const BezierCurve2& c, double noise) {
  const Point2 p0 = c.control_point(0);
  Point2 dir = c.control_point(c.n) - p0;
  if (norm(dir) <= noise) {
    double far = 0.0;
    for (int k = 1; k <= c.n; ++k) {
      const Point2 d = c.control_point(k) - p0;
      if (norm(d) > far) {
        far = norm(d);
        dir = d;
      }
    }
    if (far == 0.0) dir = {1.0, 0.0};  // a single point: any direction bounds it
  }
  const double len = norm(dir);
  FatLine f;
  f.normal = {-dir.y / len, dir.x / len};
  f.offset = -dot(f.normal, p0);
  f.d_min = std::numeric_limits<double>::infinity();
  f.d_max = -f.d_min;
  for (int k = 0; k <= c.n; ++k) {
    const double d = f.distance(c.control_point(k));
    f.d_min = std::min(f.d_min, d);
    f.d_max = std::max(f.d_max, d);
  }
  return f;
}

struct FatLineClip {
  ParameterRange range;     // parameters of the clipped piece that may lie in the band
  double d_min, d_max;      // distances of the piece's control points to the line
};

// Clip piece c to the fat line widened by `noise` on both sides. With C = (X, Y)/W and
// W > 0, dmin <= dist(C) <= dmax holds exactly where
//   g = n.X + offset W - dmin W >= 0   and   h = n.X + offset W - dmax W <= 0,
// two Bernstein functions of c's degree, each clipped against its half-line.
inline FatLineClip clip_to_fat_line(const BezierCurve2& c, const FatLine& f, double noise) {
  const int n = c.n;
  double g[kMaxDegree + 1], h[kMaxDegree + 1];
  FatLineClip out;
  out.d_min = std::numeric_limits<double>::infinity();
  out.d_max = -out.d_min;
  const double lo = f.d_min - noise, hi = f.d_max + noise;
  for (int k = 0; k <= n; ++k) {
    const double e = f.normal.x * c.x[k] + f.normal.y * c.y[k] + f.offset * c.w[k];
    g[k] = e - lo * c.w[k];
    h[k] = e - hi * c.w[k];
    const double d = e / c.w[k];
    out.d_min = std::min(out.d_min, d);
    out.d_max = std::max(out.d_max, d);
  }
  const double inf = std::numeric_limits<double>::infinity();
  const ParameterRange above = clip_to_hull(g, n, 0.0, inf);
  const ParameterRange below = clip_to_hull(h, n, -inf, 0.0);
  out.range = {std::max(above.lo, below.lo), std::min(above.hi, below.hi)};
  return out;
}

}  // namespace illustrator
