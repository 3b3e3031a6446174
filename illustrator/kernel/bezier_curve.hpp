// Planar rational Bezier curves in homogeneous form: C(t) = (X(t), Y(t)) / W(t) with
// X, Y, W Bernstein polynomials of one degree. A polynomial curve has W = 1. Positive
// weights keep the curve inside the convex hull of its projected control points, which
// is what fat-line clipping relies on.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "bernstein.hpp"
#include "roots.hpp"

namespace illustrator {

struct Point2 {
  double x = 0.0, y = 0.0;
};
inline Point2 operator-(Point2 a, Point2 b) { return {a.x - b.x, a.y - b.y}; }
inline Point2 operator+(Point2 a, Point2 b) { return {a.x + b.x, a.y + b.y}; }
inline Point2 operator*(double s, Point2 a) { return {s * a.x, s * a.y}; }
inline double dot(Point2 a, Point2 b) { return a.x * b.x + a.y * b.y; }
inline double cross(Point2 a, Point2 b) { return a.x * b.y - a.y * b.x; }
// sqrt, not hypot: coordinates are far from overflow and hypot is several times slower.
inline double norm(Point2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }

// Distance of q to the segment a-b (a point if a = b).
inline double segment_distance(Point2 q, Point2 a, Point2 b) {
  const Point2 ab = b - a;
  const double f = std::clamp(dot(q - a, ab) / std::max(dot(ab, ab), DBL_MIN), 0.0, 1.0);
  return norm(a + f * ab - q);
}

struct BezierCurve2 {
  int n = 0;              // degree
  bool rational = false;  // some weight differs from 1
  double x[kMaxDegree + 1], y[kMaxDegree + 1], w[kMaxDegree + 1];

  Point2 control_point(int k) const { return {x[k] / w[k], y[k] / w[k]}; }
};

// The piece of c on [a, b], reparametrised to [0, 1]. Restricting the homogeneous
// coordinates is exact projectively, so one routine serves polynomial and rational.
inline void restrict_curve(const BezierCurve2& c, double a, double b, BezierCurve2& out) {
  out.n = c.n;
  out.rational = c.rational;
  bernstein_restrict(c.x, c.n, a, b, out.x);
  bernstein_restrict(c.y, c.n, a, b, out.y);
  if (c.rational) {
    bernstein_restrict(c.w, c.n, a, b, out.w);
  } else {
    for (int k = 0; k <= c.n; ++k) out.w[k] = 1.0;
  }
}

// Position and first two derivatives at t, by the quotient rule on X/W:
// C' = (X' - C W') / W,  C'' = (X'' - 2 C' W' - C W'') / W.
struct CurveJet {
  Point2 p, d1, d2;
};

inline CurveJet curve_jet(const BezierCurve2& c, double t) {
  const int n = c.n;
  double dx[kMaxDegree], dy[kMaxDegree], dw[kMaxDegree];
  double ddx[kMaxDegree], ddy[kMaxDegree], ddw[kMaxDegree];
  const double X = bernstein_eval(c.x, n, t), Y = bernstein_eval(c.y, n, t),
               W = bernstein_eval(c.w, n, t);
  double X1 = 0, Y1 = 0, W1 = 0, X2 = 0, Y2 = 0, W2 = 0;
  if (n >= 1) {
    bernstein_derivative(c.x, n, dx);
    bernstein_derivative(c.y, n, dy);
    bernstein_derivative(c.w, n, dw);
    X1 = bernstein_eval(dx, n - 1, t);
    Y1 = bernstein_eval(dy, n - 1, t);
    W1 = bernstein_eval(dw, n - 1, t);
  }
  if (n >= 2) {
    bernstein_derivative(dx, n - 1, ddx);
    bernstein_derivative(dy, n - 1, ddy);
    bernstein_derivative(dw, n - 1, ddw);
    X2 = bernstein_eval(ddx, n - 2, t);
    Y2 = bernstein_eval(ddy, n - 2, t);
    W2 = bernstein_eval(ddw, n - 2, t);
  }
  CurveJet j;
  j.p = {X / W, Y / W};
  j.d1 = {(X1 - j.p.x * W1) / W, (Y1 - j.p.y * W1) / W};
  j.d2 = {(X2 - 2 * j.d1.x * W1 - j.p.x * W2) / W, (Y2 - 2 * j.d1.y * W1 - j.p.y * W2) / W};
  return j;
}

// de Casteljau on the three coordinates at once (the same arithmetic as bernstein_eval
// on each), with the loops of the low degrees that most lines have unrolled at compile
// time: flattening and sampling evaluate hundreds of thousands of points.
template <int N>
Point2 curve_point_of_degree(const BezierCurve2& c, int n, double t) {
  constexpr int cap = N > 0 ? N : kMaxDegree;
  double x[cap + 1], y[cap + 1], w[cap + 1];
  if constexpr (N > 0) n = N;
  for (int k = 0; k <= n; ++k) {
    x[k] = c.x[k];
    y[k] = c.y[k];
    w[k] = c.w[k];
  }
  const double s = 1.0 - t;
  for (int r = 1; r <= n; ++r)
    for (int k = 0; k <= n - r; ++k) {
      x[k] = s * x[k] + t * x[k + 1];
      y[k] = s * y[k] + t * y[k + 1];
      w[k] = s * w[k] + t * w[k + 1];
    }
  return {x[0] / w[0], y[0] / w[0]};
}

inline Point2 curve_point(const BezierCurve2& c, double t) {
  switch (c.n) {
    case 1: return curve_point_of_degree<1>(c, 1, t);
    case 2: return curve_point_of_degree<2>(c, 2, t);
    case 3: return curve_point_of_degree<3>(c, 3, t);
    default: return curve_point_of_degree<0>(c, c.n, t);
  }
}

// Axis-aligned box of the projected control points (it contains the curve).
struct Box2 {
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  double diagonal() const { return std::hypot(x1 - x0, y1 - y0); }
};

inline Box2 control_box(const BezierCurve2& c) {
  Box2 b;
  for (int k = 0; k <= c.n; ++k) {
    const Point2 p = c.control_point(k);
    b.x0 = std::min(b.x0, p.x);
    b.x1 = std::max(b.x1, p.x);
    b.y0 = std::min(b.y0, p.y);
    b.y1 = std::max(b.y1, p.y);
  }
  return b;
}

inline bool boxes_meet(const Box2& a, const Box2& b, double margin) {
  return a.x0 <= b.x1 + margin && b.x0 <= a.x1 + margin && a.y0 <= b.y1 + margin &&
         b.y0 <= a.y1 + margin;
}

// Parameter tolerance of the root solves inside point_on_curve. The solver's chord step
// on the last interval makes a simple root accurate far below this, and a tolerance
// above the rounding band keeps simple roots out of the double-double refinement.
constexpr double kFootParameterTol = 1e-13;

// Parameters t where c passes within `distance` of p, ascending; returns how many (at
// most c.n per coordinate and the two ends, 2 c.n + 2 in all, written to out). C(t) = p needs
// X - p_x W = 0 and Y - p_y W = 0 together: candidates are the roots of either, kept
// where the point really is that close.
inline int point_on_curve(const BezierCurve2& c, Point2 p, double distance, double* out,
                          int& iterations) {
  const int n = c.n;
  double fx[kMaxDegree + 1], fy[kMaxDegree + 1];
  for (int k = 0; k <= n; ++k) {
    fx[k] = c.x[k] - p.x * c.w[k];
    fy[k] = c.y[k] - p.y * c.w[k];
  }
  // The curve's ends first: p can lie beyond an end within `distance`, where neither
  // coordinate equation has a root in [0, 1] (two collinear lines end to end, their
  // ends a rounding error apart, one along the other).
  double cand[2 * kMaxDegree + 4];
  int count = 0;
  cand[count++] = 0.0;
  cand[count++] = 1.0;
  for (const double* f : {fx, fy}) {
    const int decided = sign_decided_roots(f, n, kFootParameterTol, cand + count, iterations);
    if (decided >= 0) {
      count += decided;
      continue;
    }
    RootsResult r = bernstein_roots(f, n, kFootParameterTol, false, kDefaultMaxIterations,
                                    cand + count);
    iterations += r.iterations;
    // A zero polynomial means the curve lies on the line x = p_x (or y = p_y): the other
    // coordinate decides. Other statuses leave no candidates from this coordinate.
    if (r.status == Status::ok) count += r.count;
  }
  std::sort(cand, cand + count);
  int found = 0;
  for (int i = 0; i < count; ++i) {
    if (found > 0 && cand[i] - out[found - 1] <= kFootParameterTol) continue;
    if (norm(curve_point(c, cand[i]) - p) <= distance) out[found++] = cand[i];
  }
  return found;
}

}  // namespace illustrator
