// The step Bezier clipping is named after: the control points (k/n, c_k) of a Bernstein
// function contain its graph in their convex hull, so the graph can meet a horizontal
// band [y_lo, y_hi] only at parameters where the hull does (Sederberg & Nishita 1990;
// seed paper section 2).
#pragma once

#include <algorithm>
#include <cfloat>

namespace illustrator {

// The clipped interval is widened by this fraction of the current interval so that the
// rounding of the hull/band crossings (a few ulps) can never cut off a root lying on
// the clip boundary. At 8 eps it costs nothing: convergence is relative to the interval.
constexpr double kClipSlack = 8 * DBL_EPSILON;

struct ParameterRange {
  double lo = 1.0;
  double hi = 0.0;
  bool empty() const { return lo > hi; }
};

// The range of t in [0, 1] where the convex hull of (k/n, c_k), k = 0..n, meets the band
// y_lo <= y <= y_hi. The hull meets the band in a convex polygon whose extreme t lie at
// hull vertices inside the band or where a hull edge crosses a band edge; every hull edge
// is a segment between two control points, and chords between other pairs lie inside the
// hull, so taking all pairs gives the exact range. O(n^2) with tiny constants; n <= 64.
inline ParameterRange clip_to_hull(const double* c, int n, double y_lo, double y_hi) {
  ParameterRange r;
  const double inv_n = 1.0 / n;
  auto take = [&r](double t) {
    r.lo = std::min(r.lo, t);
    r.hi = std::max(r.hi, t);
  };
  for (int i = 0; i <= n; ++i) {
    if (c[i] >= y_lo && c[i] <= y_hi) take(i * inv_n);
  }
  for (int i = 0; i <= n; ++i) {
    for (int j = i + 1; j <= n; ++j) {
      const double ci = c[i], cj = c[j];
      // A band edge y = e lies strictly between ci and cj: the segment crosses it at
      // t = (i + (j - i) (e - ci) / (cj - ci)) / n.
      for (double e : {y_lo, y_hi}) {
        if ((ci < e && cj > e) || (ci > e && cj < e)) {
          take((i + (j - i) * ((e - ci) / (cj - ci))) * inv_n);
        }
      }
    }
  }
  if (r.empty()) return r;
  const double slack = kClipSlack;
  r.lo = std::max(0.0, r.lo - slack);
  r.hi = std::min(1.0, r.hi + slack);
  return r;
}

}  // namespace illustrator
