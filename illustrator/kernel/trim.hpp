// Is a point of a face's parameter space inside its trim loops? By the winding number of
// the loops around it, counted on the horizontal half-line to its right (DESIGN.md,
// "Ray/patch": crossing count solved by Bezier clipping). Points within (eps_u, eps_v) of
// a loop count as inside, so that a ray through an edge shared by two faces hits at
// least one of them: a closed solid must not leak.
#pragma once

#include <algorithm>
#include <cmath>

#include "bernstein.hpp"
#include "roots.hpp"

namespace illustrator {

// The loops of all faces, flattened. Segment k has degree seg_degree[k] and its control
// points (w u, w v, w) start at point seg_first[k]; loop l is segments
// [loop_first[l], loop_first[l + 1]); face f is loops [face_first[f], face_first[f + 1]).
// A face with no loops is untrimmed (its patches' rectangles are the whole face).
struct TrimLoops {
  const double* points = nullptr;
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

namespace detail {

// Winding contribution of the segment's crossings of the line (axis = 1: v = level, the
// half-line at u > at; axis = 0: u = level, v > at), with the level nudged infinitely
// far to the positive side, so that a vertex on the line counts as below it and shared
// end points are counted once. Sets `near` if a crossing lies within eps of `at`.
inline int segment_winding(const double* p, int deg, int axis, double level, double at,
                           double eps, bool& near, int& iterations) {
  double g[kMaxDegree + 1], along_h[kMaxDegree + 1], weight[kMaxDegree + 1];
  double lo = INFINITY, hi = -INFINITY, along_hi = -INFINITY, along_lo = INFINITY;
  for (int k = 0; k <= deg; ++k) {
    const double w = p[3 * k + 2];
    const double across = p[3 * k + axis] / w, along = p[3 * k + (1 - axis)] / w;
    g[k] = p[3 * k + axis] - level * w;
    along_h[k] = p[3 * k + (1 - axis)];
    weight[k] = w;
    lo = std::min(lo, across);
    hi = std::max(hi, across);
    along_lo = std::min(along_lo, along);
    along_hi = std::max(along_hi, along);
  }
  // The segment's box must straddle the line and reach the half-line (or its
  // neighbourhood) to cross it.
  if (lo > level || hi < level || along_hi < at - eps) return 0;
  double roots[kMaxDegree];
  const RootsResult r = bernstein_roots(g, deg, kTrimRootTol, false, kDefaultMaxIterations, roots);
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
    const double pos = bernstein_eval(along_h, deg, s) / bernstein_eval(weight, deg, s);
    if (std::fabs(pos - at) <= eps) near = true;
    if (pos <= at) continue;
    double step = kSideStep;
    if (i > 0) step = std::min(step, 0.5 * (s - roots[i - 1]));
    if (i + 1 < r.count) step = std::min(step, 0.5 * (roots[i + 1] - s));
    const bool above_before = s > 0.0 && bernstein_eval(g, deg, std::max(0.0, s - step)) > 0.0;
    const bool above_after = s < 1.0 && bernstein_eval(g, deg, std::min(1.0, s + step)) > 0.0;
    winding += int(above_after) - int(above_before);
  }
  return winding;
}

}  // namespace detail

// Where a point lies on its face: inside the loops, outside them but within the
// tolerance of one (the face's fuzzy boundary), or outside.
enum class TrimSide { outside, near, inside };

inline TrimSide classify_trim(const TrimLoops& T, int face, double u, double v, double eps_u,
                              double eps_v, int& iterations) {
  const int l0 = T.face_first[face], l1 = T.face_first[face + 1];
  if (l0 == l1) return TrimSide::inside;
  int winding = 0;
  bool near = false;
  for (int l = l0; l < l1; ++l) {
    for (int k = T.loop_first[l]; k < T.loop_first[l + 1]; ++k) {
      winding += detail::segment_winding(T.points + 3 * T.seg_first[k], T.seg_degree[k], 1, v, u,
                                         eps_u, near, iterations);
    }
  }
  if (winding != 0) return TrimSide::inside;
  if (near) return TrimSide::near;
  // Outside by the horizontal count; a boundary running nearly along that line is only
  // seen close by a vertical one, and a corner that neither line meets (the point lies
  // off both of its segments' ends) by its vertex.
  for (int l = l0; l < l1 && !near; ++l) {
    for (int k = T.loop_first[l]; k < T.loop_first[l + 1] && !near; ++k) {
      const double* p = T.points + 3 * T.seg_first[k];
      detail::segment_winding(p, T.seg_degree[k], 0, u, v, eps_v, near, iterations);
      near = near || (std::fabs(p[0] / p[2] - u) <= eps_u && std::fabs(p[1] / p[2] - v) <= eps_v);
    }
  }
  return near ? TrimSide::near : TrimSide::outside;
}

// Inside face f's loops, or within (eps_u, eps_v) of one of them?
inline bool inside_trim(const TrimLoops& T, int face, double u, double v, double eps_u,
                        double eps_v, int& iterations) {
  return classify_trim(T, face, u, v, eps_u, eps_v, iterations) != TrimSide::outside;
}

}  // namespace illustrator
