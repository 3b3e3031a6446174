// Is a point of a face's parameter space inside its trim loops? By the winding number of
// the loops around it, counted on the horizontal half-line to its right (DESIGN.md,
// "Ray/patch": crossing count solved by Bezier clipping). Points within (eps_u, eps_v) of
// a loop count as inside, so that a ray through an edge shared by two faces hits at
// least one of them: a closed solid must not leak.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "bernstein.hpp"
#include "roots.hpp"

namespace illustrator {

// An axis-aligned rectangle of a face's parameter space.
struct ParamBox {
  double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;

  bool meets(const ParamBox& b) const { return u0 <= b.u1 && b.u0 <= u1 && v0 <= b.v1 && b.v0 <= v1; }
  ParamBox grown(double du, double dv) const { return {u0 - du, u1 + du, v0 - dv, v1 + dv}; }
  double size() const { return std::max(u1 - u0, v1 - v0); }
};

// Segment boxes grow by this fraction of their coordinates' magnitude: the rounding of
// the quotients, and of de Casteljau where a segment is split, so that the box still
// holds the curve.
constexpr double kSegmentBoxRound = 1e-12;

// The box of a trim curve's control points (w u, w v, w), which holds the curve where
// the weights are positive; the whole plane where one is not.
inline ParamBox segment_box(const double* p, int degree) {
  ParamBox b;
  for (int k = 0; k <= degree; ++k) {
    const double w = p[3 * k + 2];
    if (!(w > 0.0)) return {-INFINITY, INFINITY, -INFINITY, INFINITY};
    const double u = p[3 * k] / w, v = p[3 * k + 1] / w;
    b = {std::min(b.u0, u), std::max(b.u1, u), std::min(b.v0, v), std::max(b.v1, v)};
  }
  const double round = kSegmentBoxRound *
                       std::max({std::fabs(b.u0), std::fabs(b.u1), std::fabs(b.v0), std::fabs(b.v1)});
  return b.grown(round, round);
}

// The loops of all faces, flattened. Segment k has degree seg_degree[k] and its control
// points (w u, w v, w) start at point seg_first[k]; loop l is segments
// [loop_first[l], loop_first[l + 1]); face f is loops [face_first[f], face_first[f + 1]).
// A face with no loops is untrimmed (its patches' rectangles are the whole face).
// boxes[k] is segment_box of segment k.
struct TrimLoops {
  const double* points = nullptr;
  const ParamBox* boxes = nullptr;
  const int* seg_first = nullptr;
  const int* seg_degree = nullptr;
  const int* loop_first = nullptr;
  const int* face_first = nullptr;
};

// Root solves on trim segments: a simple crossing of the test line is located far below
// the boundary tolerance by then.
constexpr double kTrimRootTol = 1e-12;

// Offset on each side of a root at which the sign of the crossing function is read,
// shrunk to half the gap to a neighbouring root.
constexpr double kSideStep = 1e-9;

// Closed-form roots of a conic trim segment this close to an end are left to
// bernstein_roots (the formula's error is a few ulps of the parameter; which side of
// the end a root falls decides how a vertex on the test line is counted).
constexpr double kConicEndSlack = 1e-12;

// A conic segment's closed-form roots are trusted where the discriminant is at least
// this fraction of its terms (the two roots then lie at least ~2e-4 of the terms' scale
// apart, far beyond the rounding of a few ulps the discriminant carries).
constexpr double kConicSeparation = 1e-8;

// A crossing of the test line lies within this many eps of the point along the line at
// most, if the point is within eps of the curve there: the curve crosses one of the two
// lines (horizontal, vertical) at 45 degrees or more, where the distance along that
// line is at most sqrt(2) times the distance to the curve.
constexpr double kNearAlongReach = 1.4142135623730951;

namespace detail {

// Is a crossing of the test line `offset` from the point along it (a distance in the
// line's coordinate), where the curve's tangent is (d_along, d_across), within eps of
// the point? In the metric that makes (eps_along, eps_across) a unit square, the distance
// to the curve's tangent line there is the offset times the sine of the crossing angle.
inline bool crossing_near(double offset, double d_along, double d_across, double eps_along,
                          double eps_across) {
  const double off = std::fabs(offset);
  if (off <= eps_along) return true;
  if (off > kNearAlongReach * eps_along || !(eps_across > 0.0)) return false;
  const double a = d_along / eps_along, c = d_across / eps_across;
  return off / eps_along * std::fabs(c) <= std::hypot(a, c);
}

// The crossings of the line by a straight segment (g linear): its one sign change in
// closed form, and an end on the line; as bernstein_roots, Status::zero_polynomial if
// g vanishes.
inline RootsResult line_roots(const double* g, double* roots) {
  RootsResult r;
  if (g[0] == 0.0 && g[1] == 0.0) {
    r.status = Status::zero_polynomial;
  } else if (g[0] == 0.0) {
    roots[r.count++] = 0.0;
  } else if (g[1] == 0.0) {
    roots[r.count++] = 1.0;
  } else if ((g[0] < 0.0) != (g[1] < 0.0)) {
    roots[r.count++] = std::clamp(g[0] / (g[0] - g[1]), 0.0, 1.0);
  }
  return r;
}

// The crossings of the line by a conic segment (g quadratic: circles and ellipses of
// the parameter plane, the trims of holes): the roots strictly inside (0, 1) in closed
// form, by the stable quadratic formula on the power form a s^2 + 2 h s + c. False
// where that is not to be trusted, and bernstein_roots decides: an end on the line or
// within rounding of it (the formula would put its root a hair to either side), or a
// count of roots whose parity disagrees with the signs at the ends.
inline bool conic_roots(const double* g, double* roots, RootsResult& r) {
  if (g[0] == 0.0 || g[2] == 0.0) return false;
  const double a = g[0] - 2.0 * g[1] + g[2], h = g[1] - g[0], c = g[0];
  double found[2];
  int n = 0;
  if (a == 0.0) {
    if (h != 0.0) found[n++] = -c / (2.0 * h);
  } else {
    // Near a double root (a test line nearly tangent to the conic) the discriminant is
    // rounding noise and the roots' places with it: clipping decides there.
    const double disc = h * h - a * c, noise = kConicSeparation * std::max(h * h, std::fabs(a * c));
    if (std::fabs(disc) < noise) return false;
    if (disc > 0.0) {
      const double q = -(h + std::copysign(std::sqrt(disc), h));
      found[n++] = q / a;
      if (q != 0.0) found[n++] = c / q;
    }
  }
  if (n == 2 && found[0] > found[1]) std::swap(found[0], found[1]);
  r = RootsResult{};
  for (int i = 0; i < n; ++i) {
    if (std::fabs(found[i]) <= kConicEndSlack || std::fabs(found[i] - 1.0) <= kConicEndSlack) return false;
    if (found[i] > 0.0 && found[i] < 1.0) roots[r.count++] = found[i];
  }
  return (r.count % 2 == 1) == ((g[0] < 0.0) != (g[2] < 0.0));
}

// Winding contribution of the segment's crossings of the line (axis = 1: v = level, the
// half-line at u > at; axis = 0: u = level, v > at), with the level nudged infinitely
// far to the positive side, so that a vertex on the line counts as below it and shared
// end points are counted once. Sets `near` if the point (at, level) lies within eps
// along the line and eps_across across it of the curve where it crosses the line
// (crossing_near).
inline int segment_winding(const double* p, const ParamBox& box, int deg, int axis, double level,
                           double at, double eps, double eps_across, bool& near, int& iterations) {
  // The segment's box must straddle the line and reach the half-line (or its
  // neighbourhood) to cross it.
  const double lo = axis ? box.v0 : box.u0, hi = axis ? box.v1 : box.u1;
  const double along_lo = axis ? box.u0 : box.v0, along_hi = axis ? box.u1 : box.v1;
  const double reach = kNearAlongReach * eps;
  if (lo > level || hi < level || along_hi < at - reach) return 0;
  // A segment wholly beyond the point's neighbourhood along the half-line: each of its
  // crossings counts, the sides at consecutive crossings agree, and so the contributions
  // telescope to the sides of its ends, which are its first and last coefficients (over
  // positive weights; an end on the line is below it, as the nudge says). No root is
  // sought: most segments a half-line meets lie there, and the roots of degree-8 trims
  // (a thread's helix on a B-spline face) took half of a screw's drawing time.
  if (along_lo > at + reach) {
    const double g0 = p[axis] - level * p[2], g1 = p[3 * deg + axis] - level * p[3 * deg + 2];
    return int(g1 > 0.0) - int(g0 > 0.0);
  }
  double g[kMaxDegree + 1], along_h[kMaxDegree + 1], weight[kMaxDegree + 1];
  for (int k = 0; k <= deg; ++k) {
    const double w = p[3 * k + 2];
    g[k] = p[3 * k + axis] - level * w;
    along_h[k] = p[3 * k + (1 - axis)];
    weight[k] = w;
  }
  double roots[kMaxDegree];
  RootsResult r;
  if (deg == 1)
    r = line_roots(g, roots);
  else if (!(deg == 2 && conic_roots(g, roots, r)))
    r = bernstein_roots(g, deg, kTrimRootTol, false, kDefaultMaxIterations, roots);
  iterations += r.iterations;
  if (r.status == Status::zero_polynomial) {
    // The segment lies on the line: it bounds the point only if it spans it.
    if (along_lo <= at + eps && along_hi >= at - eps) near = true;
    return 0;
  }
  if (r.status != Status::ok) return 0;
  int winding = 0;
  for (int i = 0; i < r.count; ++i) {
    const double s = roots[i];
    const double w = bernstein_eval(weight, deg, s), a_h = bernstein_eval(along_h, deg, s);
    const double pos = a_h / w;
    if (!near && std::fabs(pos - at) <= reach) {
      // The tangent (d along, d across) at the crossing, up to the common factor
      // 1 / w^2: along = a_h / w, and across - level = g / w with g = 0 here.
      const double dw = bernstein_slope(weight, deg, s);
      near = crossing_near(pos - at, bernstein_slope(along_h, deg, s) * w - a_h * dw,
                           bernstein_slope(g, deg, s) * w, eps, eps_across);
    }
    if (pos <= at) continue;
    double step = kSideStep;
    if (i > 0) step = std::min(step, 0.5 * (s - roots[i - 1]));
    if (i + 1 < r.count) step = std::min(step, 0.5 * (roots[i + 1] - s));
    // The sides are read at the segment's ends where a root lies within the step of
    // one: an end on the line (g = 0) is below it, as the nudge says; an end a hair off
    // it is on its own side (a root clipping places at the end itself, the true sign
    // change within its tolerance of it, is still a crossing).
    const bool above_before = bernstein_eval(g, deg, std::max(0.0, s - step)) > 0.0;
    const bool above_after = bernstein_eval(g, deg, std::min(1.0, s + step)) > 0.0;
    winding += int(above_after) - int(above_before);
  }
  return winding;
}

}  // namespace detail

// Where a point lies on its face: inside the loops (`rim`: within the tolerance of one,
// where a neighbour face's hit may be the same crossing), outside them but within the
// tolerance of one (`near`: the face's fuzzy boundary), or outside.
enum class TrimSide { outside, near, rim, inside };

// `find_rim`: tell rim from inside (a second, vertical pass where the horizontal one saw
// no loop near); without it a point inside the loops is `inside`.
inline TrimSide classify_trim(const TrimLoops& T, int face, double u, double v, double eps_u,
                              double eps_v, int& iterations, bool find_rim = false) {
  const int l0 = T.face_first[face], l1 = T.face_first[face + 1];
  if (l0 == l1) return TrimSide::inside;
  int winding = 0;
  bool near = false;
  for (int l = l0; l < l1; ++l) {
    for (int k = T.loop_first[l]; k < T.loop_first[l + 1]; ++k) {
      winding += detail::segment_winding(T.points + 3 * T.seg_first[k], T.boxes[k], T.seg_degree[k],
                                         1, v, u, eps_u, eps_v, near, iterations);
    }
  }
  // A boundary running nearly along the horizontal line is only seen close by a
  // vertical one, and a corner that neither line meets (the point lies off both of its
  // segments' ends) by its vertex.
  auto near_vertically = [&] {
    for (int l = l0; l < l1 && !near; ++l) {
      for (int k = T.loop_first[l]; k < T.loop_first[l + 1] && !near; ++k) {
        const double* p = T.points + 3 * T.seg_first[k];
        detail::segment_winding(p, T.boxes[k], T.seg_degree[k], 0, u, v, eps_v, eps_u, near, iterations);
        near = near || (std::fabs(p[0] / p[2] - u) <= eps_u && std::fabs(p[1] / p[2] - v) <= eps_v);
      }
    }
    return near;
  };
  if (winding != 0) return find_rim && (near || near_vertically()) ? TrimSide::rim : TrimSide::inside;
  return near || near_vertically() ? TrimSide::near : TrimSide::outside;
}

// Inside face f's loops, or within (eps_u, eps_v) of one of them?
inline bool inside_trim(const TrimLoops& T, int face, double u, double v, double eps_u,
                        double eps_v, int& iterations) {
  return classify_trim(T, face, u, v, eps_u, eps_v, iterations) != TrimSide::outside;
}

}  // namespace illustrator
