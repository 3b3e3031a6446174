// Polylines that follow planar rational Bezier curves within a chord error: uniform
// chords in the parameter, their number doubled until the curve's point at the middle
// parameter of every chord lies within the error of that chord. Counting the chords and
// writing the points are two calls, so a batch sizes its output before filling it.
#pragma once

#include "bezier_curve.hpp"

namespace illustrator {

// Chords of c (on [0, 1]) that pass: `start`, doubled until they pass or reach
// `max_chords`. A degree-1 curve is its one chord (a rational line stays a line), and so
// is a curve whose control points all lie within the chord error of the chord between
// its ends: the curve lies in their hull (weights are positive). Short pieces of a
// drawing's curves mostly are: one chord where `start` would write 16.
inline int flatten_chords(const BezierCurve2& c, double chord_error, int start, int max_chords) {
  if (c.n == 1) return 1;
  const Point2 a = c.control_point(0), b = c.control_point(c.n);
  bool flat = true;
  for (int k = 1; k < c.n && flat; ++k) flat = segment_distance(c.control_point(k), a, b) <= chord_error;
  if (flat) return 1;
  for (int n = start;; n *= 2) {
    if (n >= max_chords) return n;
    bool pass = true;
    Point2 a = curve_point(c, 0.0);
    for (int i = 0; i < n && pass; ++i) {
      const Point2 b = curve_point(c, double(i + 1) / n);
      pass = segment_distance(curve_point(c, (i + 0.5) / n), a, b) <= chord_error;
      a = b;
    }
    if (pass) return n;
  }
}

// The chords + 1 points (x, y rows) of c at uniform parameters.
inline void flatten_points(const BezierCurve2& c, int chords, double* xy) {
  for (int i = 0; i <= chords; ++i) {
    const Point2 p = curve_point(c, double(i) / chords);
    xy[2 * i] = p.x;
    xy[2 * i + 1] = p.y;
  }
}

}  // namespace illustrator
