// Intersections of two planar rational Bezier curves by fat-line clipping
// (Sederberg & Nishita 1990; seed section 2.4; DESIGN.md "Curve/curve").
//
// 0. Two curves that meet only at a joint of their ends (two edges of one vertex, seen
//    in a drawing) are told apart at once by the cones of their control points there
//    (joint_only below): their joint is all they share.
// 1. End points of each curve lying on the other are found first, by root finding.
//    Two or more such coincidences may bound an overlap (two pieces of one curve),
//    confirmed both ways (confirm_overlap): from the control points where the two
//    stretches are one curve in one parametrisation or both flat along one line, else
//    by m n + 1 interior samples, since by Bezout two curves of degrees m and n that
//    share more points share a component. A caller may ask for
//    curves within a larger `coincident` distance of each other to count as one
//    (lines of a drawing that coincide within the model's tolerance, not exactly):
//    end points and samples are then accepted within that distance. Without it such a
//    pair would be clipped over all its length, for O(1/sqrt(d)) steps (see below).
// 2. Outside the overlaps, pairs of pieces are clipped alternately to each other's fat
//    line; a pair whose clips stall is split at the larger piece's middle. A pair ends
//    as a candidate when both parameter intervals are below the tolerance, or when the
//    two pieces are flat and lie inside each other's band within rounding noise: there
//    double precision cannot separate them any more (a tangency). With a `coincident`
//    distance it also ends when they do so within half that distance: what lies that
//    close does not change a drawing, and near-tangent pieces (a chain's next piece, an
//    overlap's ends, edges seen edge-on) would otherwise shrink only linearly, for
//    hundreds of steps each. Step 3 keeps only what meets exactly there, and clips
//    a near cluster where Newton finds nothing on to rounding level, unless an end
//    point of one curve lies on the other within `coincident` there, next to the other's
//    own end: the caller counts the curves as meeting at that joint, and an exact
//    crossing beside it would cut off pieces of about that distance from both ends.
// 3. Touching candidates are clustered. A cluster is polished by Newton's method on
//    P(s) = Q(t) if the curves cross there; a touch is refined on the well-conditioned
//    system "the foot point of P(s) on Q has a tangent parallel to P'(s)",
//      F(s, t) = [ (P(s) - Q(t)) . Q'(t),  P'(s) x Q'(t) ] = 0,
//    whose Jacobian is regular when the curvatures differ, unlike P = Q, which has a
//    double root there.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

#include "bezier_curve.hpp"
#include "fat_line.hpp"
#include "roots.hpp"
#include "status.hpp"

namespace illustrator {

// Geometric rounding noise of the clipping is this factor times (m + n) eps times the
// largest coordinate: distances to a fat line come from restricted control points whose
// errors grow with the degree (de Casteljau bound), and the factor covers two splits.
constexpr double kCurveNoiseFactor = 8.0;

// Crossings at an angle whose sine is below this are reported as tangential: their
// position along the curves is then determined only to about eps / sin = 2e-9 of the
// curve's size, and a caller deciding visibility must treat them as touches.
constexpr double kTangentSine = 1e-7;

// Newton polishing: steps at most, and the step size (in parameter) that counts as
// converged. Quadratic convergence from a clipped interval needs two or three.
constexpr int kNewtonSteps = 12;
constexpr double kNewtonStepTol = 4 * DBL_EPSILON;

// Pending piece pairs (depth-first) and candidate pairs per call. Capacities bound the
// work arrays; exceeding them ends the call with Status::iteration_cap.
constexpr int kPairStackCapacity = 1024;
constexpr int kMaxCandidates = 2048;

// Overlap confirmation samples per overlap, capped for high degrees (18 x 3 needs 55).
constexpr int kMaxOverlapSamples = 129;

// Newton steps of the foot-point search that confirms an overlap sample from the
// previous sample's foot: on a true overlap the foot moves little between samples and
// two or three steps reach it; a sample it does not confirm goes to the root solve.
constexpr int kFootNewtonSteps = 4;

// Curves that run within d of each other without meeting need O(1/sqrt(d)) clipping steps:
// fat lines bound a piece linearly, so pieces must shrink to sqrt(d) before the bands
// separate (measured on a cubic and its offset: 4e3 steps at d = 1e-6, 1.4e5 at 1e-9).
// The cap lets d down to about 1e-10 of the curve size finish (about 0.4 s).
constexpr int kDefaultCurveIterations = 1000000;

// Curves farther apart than this many times the noise, as their fat lines show, cannot
// meet in any of the tests below (end points count as on the other curve within 4
// noise, clipping keeps pieces within 1 noise of a band); the margin covers the rounding
// of the distances themselves. With a `coincident` distance the margin is at least
// twice it (end points are accepted within sqrt(2) times it).
constexpr double kSeparatedNoise = 8.0;

// Joints whose cones lie apart by less than this sine (30 degrees) go through the full
// test: the cone bound places what the curves share within |a - b| / sine of the joint,
// and this keeps that within twice the distance of the two ends (|a - b|), as close as
// step 3's near-joint rule leaves crossings.
constexpr double kJointSine = 0.5;

// Each of the four end points can lie on the other curve at most 2 n times (the roots of
// both coordinate equations, before duplicates are merged).
constexpr int kMaxEndPointHits = 8 * kMaxDegree + 8;

struct CurvePoint {
  double s, t;
  bool tangent;
};

struct CurveOverlap {
  double s0, s1, t0, t1;  // P(s0) = Q(t0), P(s1) = Q(t1), s0 < s1
};

struct CurveIntersectResult {
  Status status = Status::ok;
  int iterations = 0;
  int point_count = 0;
  int overlap_count = 0;
};

// Capacity of the point output: Bezout's m n, plus end-point coincidences.
inline int curve_point_capacity(int m, int n) { return std::max(1, m * n) + 4; }
// Two pieces of one curve share one parameter interval; a degenerate (point) curve can
// sit on a self-intersection of the other, hence a few more.
constexpr int kOverlapCapacity = 4;

namespace detail {

struct PiecePair {
  double s0, s1, t0, t1;
  bool touching;  // ended because the pieces coincide within noise, not by convergence
  bool near;  // ended because the pieces lie within `coincident` of each other
};

inline double sine_between(Point2 a, Point2 b) {
  const double la = norm(a), lb = norm(b);
  if (la == 0.0 || lb == 0.0) return 0.0;
  return std::fabs(cross(a, b)) / (la * lb);
}

struct Context {
  const BezierCurve2& P;
  const BezierCurve2& Q;
  double tol;        // parameter tolerance
  double noise;      // geometric rounding noise
  double coincident; // distance within which the curves count as one (>= 4 noise)
  // Pieces flat within this and inside each other's bands widened by it lie within twice
  // it of each other: clipping them further cannot change the drawing (half the
  // caller's coincident distance; the noise when it gave none).
  double near;
  int max_iterations;
  int iterations = 0;
};

// Newton on P(s) = Q(t). Converges quadratically at a crossing; returns false if the
// Jacobian [P', -Q'] is singular or the iterate leaves `box`.
inline bool polish_crossing(const Context& cx, double& s, double& t, const PiecePair& box) {
  for (int step = 0; step < kNewtonSteps; ++step) {
    const CurveJet a = curve_jet(cx.P, s), b = curve_jet(cx.Q, t);
    const Point2 r = a.p - b.p;
    // det [P', -Q']: small at small angles, where Newton still converges (the crossing
    // is merely ill-conditioned); the reach box and the residual test guard the result.
    const double det = -cross(a.d1, b.d1);
    if (det == 0.0 || !std::isfinite(det)) return false;
    // Solve [P' -Q'] (ds, dt) = -r by Cramer's rule.
    const double ds = -(r.x * -b.d1.y - -b.d1.x * r.y) / det;
    const double dt = -(a.d1.x * r.y - a.d1.y * r.x) / det;
    s += ds;
    t += dt;
    if (s < box.s0 || s > box.s1 || t < box.t0 || t > box.t1) return false;
    if (std::fabs(ds) <= kNewtonStepTol && std::fabs(dt) <= kNewtonStepTol) break;
  }
  return norm(curve_point(cx.P, s) - curve_point(cx.Q, t)) <= 4 * cx.noise;
}

// Newton on the touch system F of the header comment.
inline bool polish_touch(const Context& cx, double& s, double& t, const PiecePair& box) {
  for (int step = 0; step < kNewtonSteps; ++step) {
    const CurveJet a = curve_jet(cx.P, s), b = curve_jet(cx.Q, t);
    const Point2 r = a.p - b.p;
    const double f1 = dot(r, b.d1), f2 = cross(a.d1, b.d1);
    const double j11 = dot(a.d1, b.d1), j12 = -dot(b.d1, b.d1) + dot(r, b.d2);
    const double j21 = cross(a.d2, b.d1), j22 = cross(a.d1, b.d2);
    const double det = j11 * j22 - j12 * j21;
    if (det == 0.0 || !std::isfinite(det)) return false;
    const double ds = -(f1 * j22 - j12 * f2) / det;
    const double dt = -(j11 * f2 - f1 * j21) / det;
    s += ds;
    t += dt;
    if (!(s >= box.s0 && s <= box.s1 && t >= box.t0 && t <= box.t1)) return false;
    if (std::fabs(ds) <= kNewtonStepTol && std::fabs(dt) <= kNewtonStepTol) break;
  }
  return norm(curve_point(cx.P, s) - curve_point(cx.Q, t)) <= 4 * cx.noise;
}

// One fat-line clip: the part [lo, hi] of `clipped` (the piece on [p0, p1] of its curve)
// that may meet `by`, and whether all of it lies inside by's band when that band is
// flat within noise (the two pieces then coincide at rounding level), or within `near`.
struct ClipStep {
  bool empty, inside, near;
  double lo, hi;
};

inline ClipStep clip_step(const BezierCurve2& by, const BezierCurve2& clipped, double p0, double p1,
                          double noise, double near) {
  const FatLine line = fat_line(by, noise);
  const FatLineClip clip = clip_to_fat_line(clipped, line, noise);
  if (clip.range.empty()) return {true, false, false, 0.0, 0.0};
  auto within = [&](double d) {
    return line.width() <= d && clip.d_min >= line.d_min - d && clip.d_max <= line.d_max + d;
  };
  const double width = p1 - p0;
  return {false, within(noise), within(near), p0 + width * clip.range.lo,
          std::min(p1, p0 + width * clip.range.hi)};
}

// Step 2: clip piece pairs inside [s0,s1] x [t0,t1], appending candidates.
inline Status clip_pairs(Context& cx, PiecePair start, PiecePair* cand, int& count) {
  PiecePair stack[kPairStackCapacity];
  int top = 0;
  stack[top++] = start;
  BezierCurve2 A, B;
  while (top > 0) {
    PiecePair pp = stack[--top];
    // A and B always hold the pieces of P and Q on pp's intervals.
    restrict_curve(cx.P, pp.s0, pp.s1, A);
    restrict_curve(cx.Q, pp.t0, pp.t1, B);
    while (true) {
      if (++cx.iterations > cx.max_iterations) return Status::iteration_cap;
      const Box2 box_a = control_box(A), box_b = control_box(B);
      if (!boxes_meet(box_a, box_b, cx.noise)) break;
      const bool converged = pp.s1 - pp.s0 <= cx.tol && pp.t1 - pp.t0 <= cx.tol;
      const bool tiny = box_a.diagonal() <= cx.noise && box_b.diagonal() <= cx.noise;
      if (converged || tiny) {
        if (count == kMaxCandidates) return Status::iteration_cap;
        cand[count++] = {pp.s0, pp.s1, pp.t0, pp.t1, !converged, false};
        break;
      }
      // Clip B (Q's piece) to A's fat line, then A to the fat line of what is left of B.
      const double t_width = pp.t1 - pp.t0, s_width = pp.s1 - pp.s0;
      const ClipStep step_b = clip_step(A, B, pp.t0, pp.t1, cx.noise, cx.near);
      if (step_b.empty) break;
      const double nt0 = step_b.lo, nt1 = step_b.hi;
      restrict_curve(cx.Q, nt0, nt1, B);
      const ClipStep step_a = clip_step(B, A, pp.s0, pp.s1, cx.noise, cx.near);
      if (step_a.empty) break;
      const double ns0 = step_a.lo, ns1 = step_a.hi;
      if (step_b.inside && step_a.inside) {
        // Flat pieces inside each other's band: the curves coincide here within rounding
        // noise, so no clip or split can separate them further.
        if (count == kMaxCandidates) return Status::iteration_cap;
        cand[count++] = {ns0, ns1, nt0, nt1, true, false};
        break;
      }
      if (step_b.near && step_a.near) {
        // Within the caller's coincident distance of each other: what lies closer does
        // not show in the drawing, and step 3 keeps only what meets exactly. Clipped on,
        // near-tangent pieces (a chain's next piece, an overlap's end) shrink linearly to
        // the tolerance, hundreds of steps each.
        if (count == kMaxCandidates) return Status::iteration_cap;
        cand[count++] = {ns0, ns1, nt0, nt1, false, true};
        break;
      }
      const bool stalled = ns1 - ns0 > kMinShrink * s_width && nt1 - nt0 > kMinShrink * t_width;
      if (stalled) {
        if (top + 2 > kPairStackCapacity) return Status::iteration_cap;
        if (box_a.diagonal() >= box_b.diagonal()) {
          const double m = 0.5 * (ns0 + ns1);
          stack[top++] = {m, ns1, nt0, nt1, false, false};
          stack[top++] = {ns0, m, nt0, nt1, false, false};
        } else {
          const double m = 0.5 * (nt0 + nt1);
          stack[top++] = {ns0, ns1, m, nt1, false, false};
          stack[top++] = {ns0, ns1, nt0, m, false, false};
        }
        break;
      }
      pp = {ns0, ns1, nt0, nt1, false, false};
      restrict_curve(cx.P, ns0, ns1, A);
    }
  }
  return Status::ok;
}

// Groups candidates whose boxes touch (gaps below their own sizes or the tolerance):
// the pieces left around one intersection. Writes the cluster id of each candidate.
inline int cluster_candidates(const PiecePair* cand, int count, double tol, int* cluster) {
  for (int i = 0; i < count; ++i) cluster[i] = i;
  auto find = [&](int i) {
    while (cluster[i] != i) i = cluster[i] = cluster[cluster[i]];
    return i;
  };
  for (int i = 0; i < count; ++i) {
    for (int j = i + 1; j < count; ++j) {
      const PiecePair &a = cand[i], &b = cand[j];
      const double reach_s = std::max({a.s1 - a.s0, b.s1 - b.s0, tol});
      const double reach_t = std::max({a.t1 - a.t0, b.t1 - b.t0, tol});
      const bool near_s = a.s0 <= b.s1 + reach_s && b.s0 <= a.s1 + reach_s;
      const bool near_t = a.t0 <= b.t1 + reach_t && b.t0 <= a.t1 + reach_t;
      if (near_s && near_t) cluster[find(i)] = find(j);
    }
  }
  int groups = 0;
  int label[kMaxCandidates];
  for (int i = 0; i < count; ++i) label[i] = -1;
  for (int i = 0; i < count; ++i) {
    const int root = find(i);
    if (label[root] < 0) label[root] = groups++;
    cluster[i] = label[root];
  }
  return groups;
}

struct EndPointHit {
  double s, t;
  bool exact;  // on the other curve within rounding noise, not only within `coincident`
};

// Do all of B's control points (hence B) lie on one side of A's fat line, farther than
// `margin` from it? Then no point of B is within margin of A.
inline bool separated(const BezierCurve2& A, const BezierCurve2& B, double noise, double margin) {
  const FatLine f = fat_line(A, noise);
  bool above = true, below = true;
  for (int k = 0; k <= B.n && (above || below); ++k) {
    const double d = f.distance(B.control_point(k));
    above = above && d > f.d_max + margin;
    below = below && d < f.d_min - margin;
  }
  return above || below;
}

// Step 0. Do P and Q meet only at a joint of their ends? An end a = P(s_e) and an end
// b = Q(t_e) lie within `coincident` of each other. A curve lies in the convex hull of
// its control points, so P lies in the cone from a spanned by the directions u_i to its
// other control points, and Q in the cone from b spanned by its v_j. If the two cones
// lie apart by an angle alpha, with S = sin(min(alpha, 90 degrees)), a point a + u of P
// and a point b + v of Q are at least max(|u|, |v|) S - |a - b| apart: the curves come
// within `coincident` of each other only within (coincident + |a - b|) / S of the joint
// and cross only within |a - b| / S of it. When both far ends lie beyond that, there is
// nothing to find but the joint (step 1 would find their ends on nothing, step 2 clip
// near pieces into it): the joint is reported as a point where its ends coincide
// within rounding (the exact end-point hit), and not at all where they coincide within
// `coincident` only, as step 3 leaves near clusters at joints. Directions shorter than
// the noise (a control point on the end: an arc seen edge-on) are left out of the cone,
// their length added to |a - b|. Joint::none where the test does not apply.
enum class Joint { none, exact, near };

struct Cone {
  double middle, half_width;  // angle of the cone's axis and its half opening, radians
  double reach;               // distance from the apex to the curve's far end
  double slack;               // longest direction left out (below the noise)
};

inline bool end_cone(const BezierCurve2& c, bool at_end, double noise, Cone& cone) {
  const Point2 apex = c.control_point(at_end ? c.n : 0);
  double reference = 0.0, lo = 0.0, hi = 0.0;
  bool any = false;
  cone.slack = 0.0;
  for (int k = 1; k <= c.n; ++k) {
    const Point2 u = c.control_point(at_end ? c.n - k : k) - apex;
    const double length = norm(u);
    if (length <= noise) {
      cone.slack = std::max(cone.slack, length);
      continue;
    }
    const double angle = std::atan2(u.y, u.x);
    if (!any) {
      reference = angle;
      any = true;
      continue;
    }
    // Angles relative to the first direction, in (-pi, pi]: a cone narrower than a half
    // plane has them within an interval of width below pi.
    double rel = angle - reference;
    if (rel > M_PI) rel -= 2 * M_PI;
    if (rel <= -M_PI) rel += 2 * M_PI;
    lo = std::min(lo, rel);
    hi = std::max(hi, rel);
  }
  if (!any || hi - lo >= M_PI) return false;
  cone.middle = reference + 0.5 * (lo + hi);
  cone.half_width = 0.5 * (hi - lo);
  cone.reach = norm(c.control_point(at_end ? 0 : c.n) - apex);
  return true;
}

inline Joint joint_only(const Context& cx, double& s_joint, double& t_joint) {
  int found = 0;
  double s_e = 0.0, t_e = 0.0, gap = 0.0;
  for (const double s : {0.0, 1.0})
    for (const double t : {0.0, 1.0}) {
      const double d = norm(cx.P.control_point(s == 0.0 ? 0 : cx.P.n) - cx.Q.control_point(t == 0.0 ? 0 : cx.Q.n));
      if (d <= cx.coincident) {
        ++found;
        s_e = s;
        t_e = t;
        gap = d;
      }
    }
  // Two joints (two halves of a loop) or none: the full test.
  if (found != 1) return Joint::none;
  Cone cp, cq;
  if (!end_cone(cx.P, s_e == 1.0, cx.noise, cp) || !end_cone(cx.Q, t_e == 1.0, cx.noise, cq)) return Joint::none;
  const double between = std::fabs(std::remainder(cp.middle - cq.middle, 2 * M_PI));
  const double alpha = between - cp.half_width - cq.half_width;
  if (!(alpha > 0.0)) return Joint::none;
  const double sine = std::sin(std::min(alpha, 0.5 * M_PI));
  if (sine < kJointSine) return Joint::none;
  // The far ends lie farther from the other curve than step 1's reach (sqrt(2)
  // coincident, see end_point_hits), with the rounding of all of it as margin.
  const double offset = gap + cp.slack + cq.slack + kSeparatedNoise * cx.noise;
  const double reach = std::sqrt(2.0) * cx.coincident + offset;
  if (cp.reach * sine <= reach || cq.reach * sine <= reach) return Joint::none;
  s_joint = s_e;
  t_joint = t_e;
  return gap <= 4 * cx.noise ? Joint::exact : Joint::near;
}

// Step 1: end points of each curve on the other, within cx.coincident.
inline int end_point_hits(Context& cx, EndPointHit* hits) {
  int count = 0;
  double ts[2 * kMaxDegree + 2];
  // point_on_curve measures along a coordinate axis, up to sqrt(2) times the distance.
  const double on_curve = std::sqrt(2.0) * cx.coincident;
  const double exact = 4 * cx.noise;
  // An end point outside the other curve's control box cannot lie on it: the cheap
  // test spares the root solves for most pairs.
  const Box2 box_p = control_box(cx.P), box_q = control_box(cx.Q);
  auto inside = [&](const Box2& b, Point2 p) {
    return p.x >= b.x0 - on_curve && p.x <= b.x1 + on_curve && p.y >= b.y0 - on_curve &&
           p.y <= b.y1 + on_curve;
  };
  for (double s : {0.0, 1.0}) {
    const Point2 p = curve_point(cx.P, s);
    if (!inside(box_q, p)) continue;
    const int k = point_on_curve(cx.Q, p, on_curve, ts, cx.iterations);
    for (int i = 0; i < k; ++i) hits[count++] = {s, ts[i], norm(curve_point(cx.Q, ts[i]) - p) <= exact};
  }
  for (double t : {0.0, 1.0}) {
    const Point2 q = curve_point(cx.Q, t);
    if (!inside(box_p, q)) continue;
    const int k = point_on_curve(cx.P, q, on_curve, ts, cx.iterations);
    for (int i = 0; i < k; ++i) hits[count++] = {ts[i], t, norm(curve_point(cx.P, ts[i]) - q) <= exact};
  }
  // The same hit found from both curves (shared end points) is kept once. Exact hits
  // first; a hit within `coincident` only is the same as a kept one whose points lie
  // within that distance on both curves (its parameters, found along a coordinate axis
  // from nearly parallel curves, can differ by far more than the tolerance).
  EndPointHit found[kMaxEndPointHits];
  std::copy(hits, hits + count, found);
  int kept = 0;
  for (const bool exact_pass : {true, false}) {
    for (int i = 0; i < count; ++i) {
      const EndPointHit& h = found[i];
      if (h.exact != exact_pass) continue;
      bool dup = false;
      for (int j = 0; j < kept && !dup; ++j) {
        dup = std::fabs(h.s - hits[j].s) <= cx.tol && std::fabs(h.t - hits[j].t) <= cx.tol;
        if (!exact_pass)
          dup = dup || (norm(curve_point(cx.P, h.s) - curve_point(cx.P, hits[j].s)) <= 2 * cx.coincident &&
                        norm(curve_point(cx.Q, h.t) - curve_point(cx.Q, hits[j].t)) <= 2 * cx.coincident);
      }
      if (!dup) hits[kept++] = h;
    }
  }
  return kept;
}

// A parameter t in [t_lo, t_hi] where Q passes within `distance` of p, by Newton on the
// foot-point condition (Q(t) - p) . Q'(t) = 0 from `t`; false if it finds none.
inline bool foot_within(const BezierCurve2& Q, Point2 p, double distance, double t_lo, double t_hi,
                        double& t) {
  if (norm(curve_point(Q, t) - p) <= distance) return true;
  for (int step = 0; step < kFootNewtonSteps; ++step) {
    const CurveJet q = curve_jet(Q, t);
    const Point2 r = q.p - p;
    if (step > 0 && norm(r) <= distance) return true;
    const double slope = dot(q.d1, q.d1) + dot(r, q.d2);
    if (!(slope > 0.0)) return false;
    t = std::clamp(t - dot(r, q.d1) / slope, t_lo, t_hi);
  }
  return norm(curve_point(Q, t) - p) <= distance;
}

// A stretch of a curve: c from parameter u0 to u1 (either way), and c restricted to it
// (from the smaller parameter to the larger), which the overlap tests below share.
struct Stretch {
  const BezierCurve2& c;
  double u0, u1;
  BezierCurve2 piece;

  Stretch(const BezierCurve2& curve, double from, double to) : c(curve), u0(from), u1(to) {
    restrict_curve(c, std::min(u0, u1), std::max(u0, u1), piece);
  }
};

// Does all of stretch a lie within `coincident` of stretch b, both being flat along the
// line L through b's ends? With x along L (b's ends at 0 and l) and y across it, a lies
// in the box of its control points, |y| <= e_a, x in [x_min, x_max]; b is a continuous
// curve from x = 0 to x = l with |y| <= e_b, so it passes every x in [0, l]. A point of
// a's box at x in [0, l] is then within e_a + e_b of b, and one beyond an end by `over`
// within hypot(over, e_a) of that end. This is the overlap of edges stacked along the
// view direction (a wall's edges, arcs seen edge-on): the samples would confirm it too,
// at m n + 1 foot-point solves (8 us for two quintics; half of the pair time of an
// assembly's side view). False where it cannot tell.
inline bool flat_covers(const Stretch& a, const Stretch& b, double coincident) {
  const Point2 b0 = curve_point(b.c, b.u0), b1 = curve_point(b.c, b.u1);
  const double l = norm(b1 - b0);
  if (!(l > coincident)) return false;
  const Point2 along = (1.0 / l) * (b1 - b0), across{-along.y, along.x};
  // A stretch's largest distance across L; its extent along L goes to (x0, x1).
  double x0, x1;
  auto extent = [&](const Stretch& st) {
    const BezierCurve2& piece = st.piece;
    double e = 0.0;
    x0 = std::numeric_limits<double>::infinity();
    x1 = -x0;
    for (int k = 0; k <= piece.n; ++k) {
      const Point2 d = piece.control_point(k) - b0;
      e = std::max(e, std::fabs(dot(d, across)));
      x0 = std::min(x0, dot(d, along));
      x1 = std::max(x1, dot(d, along));
    }
    return e;
  };
  const double e_b = extent(b);
  const double e_a = extent(a);  // last: a's extent along L is the one tested
  const double over = std::max({0.0, -x0, x1 - l});
  return e_a + e_b <= coincident && std::hypot(over, e_a) <= coincident;
}

// Are stretches a and b one curve in one parametrisation, within `coincident`: the top
// and bottom edges of a hole seen along its axis, two copies of one circle? Restricted
// to their stretches (b turned to run as a does), their control points p_i, q_i and
// weights w_i, v_i (scaled to w_0 = v_0) give, at every parameter u,
//   |a(u) - b(u)| <= max |p_i - q_i| + 4 rho max |q_i - q_0|,  rho = max |w_i / v_i - 1|,
// since a(u) and b(u) are convex combinations of the p_i and q_i whose coefficients
// differ by at most 2 rho / (1 - rho) each in sum (4 rho for rho <= 1/2): each stretch
// then lies within that distance of the other, with no samples.
inline bool same_stretch(const Stretch& a, const Stretch& b, double coincident) {
  if (a.c.n != b.c.n) return false;
  const BezierCurve2 &pa = a.piece, &pb = b.piece;
  const int n = pa.n;
  const bool turn = (a.u0 > a.u1) != (b.u0 > b.u1);
  double apart = 0.0, rho = 0.0, spread = 0.0;
  const double wa = pa.w[0], wb = pb.w[turn ? n : 0];
  const Point2 q0 = pb.control_point(turn ? n : 0);
  for (int i = 0; i <= n; ++i) {
    const int j = turn ? n - i : i;
    apart = std::max(apart, norm(pa.control_point(i) - pb.control_point(j)));
    rho = std::max(rho, std::fabs((pa.w[i] / wa) / (pb.w[j] / wb) - 1.0));
    spread = std::max(spread, norm(pb.control_point(j) - q0));
  }
  return rho <= 0.5 && apart + 4 * rho * spread <= coincident;
}

// Does all of stretch a lie within `coincident` of stretch b, as `samples` samples of a
// show (m n + 1 confirm a shared component, by Bezout)? A sample counts if b passes
// within that distance of it, as the foot-point Newton shows from the previous sample's
// foot (the common case, a few curve evaluations), or within sqrt(2) times it along a
// coordinate axis (point_on_curve, two root solves).
inline bool sampled_covers(Context& cx, const Stretch& a, const Stretch& b, int samples) {
  const double t_lo = std::min(b.u0, b.u1) - cx.tol, t_hi = std::max(b.u0, b.u1) + cx.tol;
  const double foot_lo = std::max(t_lo, 0.0), foot_hi = std::min(t_hi, 1.0);
  double ts[2 * kMaxDegree + 2];
  // The first guess moves the foot by its last step (the parametrisations are alike on
  // a short stretch), from the start's half-step along the straight map b.u0 -> b.u1.
  double foot = b.u0, step = 0.5 * (b.u1 - b.u0) / samples;
  for (int k = 0; k < samples; ++k) {
    const double u = a.u0 + (a.u1 - a.u0) * (k + 0.5) / samples;
    const Point2 p = curve_point(a.c, u);
    double t = std::clamp(foot + step, foot_lo, foot_hi);
    if (foot_within(b.c, p, cx.coincident, foot_lo, foot_hi, t)) {
      step = t - foot;
      foot = t;
      continue;
    }
    const int found = point_on_curve(b.c, p, std::sqrt(2.0) * cx.coincident, ts, cx.iterations);
    bool inside = false;
    for (int i = 0; i < found && !inside; ++i) {
      inside = ts[i] >= t_lo && ts[i] <= t_hi;
      if (inside) {
        const double t = std::clamp(ts[i], foot_lo, foot_hi);
        step = t - foot;
        foot = t;
      }
    }
    if (!inside) return false;
  }
  return true;
}

// Does stretch a run one way along its chord, never turning back? Its control points
// restricted to it advance along the chord at every step: by the variation diminishing
// property (weights positive), then so does the curve.
inline bool runs_one_way(const Stretch& a) {
  const BezierCurve2& piece = a.piece;
  const Point2 chord = piece.control_point(piece.n) - piece.control_point(0);
  for (int i = 0; i < piece.n; ++i)
    if (!(dot(piece.control_point(i + 1) - piece.control_point(i), chord) > 0.0)) return false;
  return true;
}

// Is P on [a.s, b.s] the same curve as Q between a.t and b.t? Each stretch must lie
// within `coincident` of the other (same_stretch tells both at once). Where P's lies
// on Q's and Q's runs one way, Q's lies on P's too: P runs from one of its ends to the
// other within `coincident`, passing near every point of it. Where Q's turns back (a
// fold: an arc seen edge-on turns at its extreme point) it can run on beyond P's and
// back, which the check the other way catches.
inline bool confirm_overlap(Context& cx, EndPointHit a, EndPointHit b) {
  const Stretch p(cx.P, a.s, b.s), q(cx.Q, a.t, b.t);
  // Most pairs of end-point hits bound no overlap: P's middle already lies off Q.
  if (!sampled_covers(cx, p, q, 1)) return false;
  if (same_stretch(p, q, cx.coincident)) return true;
  const int samples = std::min(cx.P.n * cx.Q.n + 1, kMaxOverlapSamples);
  return (flat_covers(p, q, cx.coincident) || sampled_covers(cx, p, q, samples)) &&
         (runs_one_way(q) || flat_covers(q, p, cx.coincident) || sampled_covers(cx, q, p, samples));
}

inline bool in_overlap(const CurveOverlap& o, double s, double t, double tol) {
  return s >= o.s0 - tol && s <= o.s1 + tol && t >= std::min(o.t0, o.t1) - tol &&
         t <= std::max(o.t0, o.t1) + tol;
}

// A curve whose control points all lie within noise of one point is that point: all of
// it coincides with the other curve wherever the other passes through the point, which
// we report as overlaps [0, 1] x [t, t] (or [s, s] x [0, 1]). Returns false if neither
// curve is degenerate.
inline bool degenerate_overlaps(Context& cx, CurveOverlap* overlaps, CurveIntersectResult& res) {
  const bool p_point = control_box(cx.P).diagonal() <= cx.noise;
  const bool q_point = control_box(cx.Q).diagonal() <= cx.noise;
  if (!p_point && !q_point) return false;
  if (p_point && q_point) {
    if (norm(cx.P.control_point(0) - cx.Q.control_point(0)) <= 4 * cx.noise)
      overlaps[res.overlap_count++] = {0.0, 1.0, 0.0, 1.0};
    return true;
  }
  double found[2 * kMaxDegree + 2];
  const BezierCurve2& curve = p_point ? cx.Q : cx.P;
  const Point2 point = (p_point ? cx.P : cx.Q).control_point(0);
  const int k = point_on_curve(curve, point, 4 * cx.noise, found, cx.iterations);
  for (int i = 0; i < k && res.overlap_count < kOverlapCapacity; ++i)
    overlaps[res.overlap_count++] = p_point ? CurveOverlap{0.0, 1.0, found[i], found[i]}
                                            : CurveOverlap{found[i], found[i], 0.0, 1.0};
  return true;
}

}  // namespace detail

// Intersections of P and Q; points (capacity curve_point_capacity) and overlaps
// (capacity kOverlapCapacity) written to the outputs, points ordered by s. Pieces
// within `coincident` of each other between two end-point hits are reported as
// overlaps (0: within rounding noise only); points are always exact.
inline CurveIntersectResult intersect_curves(const BezierCurve2& P, const BezierCurve2& Q, double tol,
                                             int max_iterations, CurvePoint* points,
                                             CurveOverlap* overlaps, double coincident = 0.0) {
  using namespace detail;
  CurveIntersectResult res;
  double scale = 0.0;
  for (const BezierCurve2* c : {&P, &Q}) {
    if (c->n > kMaxDegree) {
      res.status = Status::degree_too_high;
      return res;
    }
    for (int k = 0; k <= c->n; ++k) {
      if (!(std::isfinite(c->x[k]) && std::isfinite(c->y[k]) && std::isfinite(c->w[k]) &&
            c->w[k] > 0.0)) {
        res.status = Status::invalid_input;
        return res;
      }
      const Point2 p = c->control_point(k);
      if (!(std::isfinite(p.x) && std::isfinite(p.y))) {
        res.status = Status::invalid_input;
        return res;
      }
      scale = std::max({scale, std::fabs(p.x), std::fabs(p.y)});
    }
  }
  const double noise = kCurveNoiseFactor * (P.n + Q.n) * DBL_EPSILON * std::max(scale, DBL_MIN);
  Context cx{P, Q, tol, noise, std::max(coincident, 4 * noise), std::max(noise, 0.5 * coincident),
             max_iterations};
  const int capacity = curve_point_capacity(P.n, Q.n);
  // Most pairs whose boxes meet in a drawing lie apart: one fat line tells, before any
  // root solve.
  const double margin = std::max(kSeparatedNoise * cx.noise, 2 * cx.coincident);
  if (separated(P, Q, cx.noise, margin) || separated(Q, P, cx.noise, margin)) return res;
  if (degenerate_overlaps(cx, overlaps, res)) {
    res.iterations = cx.iterations;
    return res;
  }
  double s_joint, t_joint;
  const Joint joint = joint_only(cx, s_joint, t_joint);
  if (joint == Joint::exact) {
    const double sine = sine_between(curve_jet(P, s_joint).d1, curve_jet(Q, t_joint).d1);
    points[res.point_count++] = {s_joint, t_joint, sine <= kTangentSine};
  }
  if (joint != Joint::none) return res;

  // 1. End-point coincidences and overlaps.
  EndPointHit hits[kMaxEndPointHits];
  const int hit_count = end_point_hits(cx, hits);
  std::sort(hits, hits + hit_count, [](auto& a, auto& b) { return a.s < b.s; });
  for (int i = 0; i < hit_count && res.overlap_count < kOverlapCapacity; ++i) {
    for (int j = hit_count - 1; j > i; --j) {
      if (hits[j].s - hits[i].s <= cx.tol || std::fabs(hits[j].t - hits[i].t) <= cx.tol) continue;
      bool covered = false;
      for (int k = 0; k < res.overlap_count; ++k)
        covered = covered || (in_overlap(overlaps[k], hits[i].s, hits[i].t, cx.tol) &&
                              in_overlap(overlaps[k], hits[j].s, hits[j].t, cx.tol));
      if (covered || !confirm_overlap(cx, hits[i], hits[j])) continue;
      overlaps[res.overlap_count++] = {hits[i].s, hits[j].s, hits[i].t, hits[j].t};
      break;  // the widest overlap starting at hit i
    }
  }

  // 2. Clip every pair of parameter intervals between overlap ends, except the pairs
  //    that are the overlaps themselves.
  double s_cuts[2 * kOverlapCapacity + 2], t_cuts[2 * kOverlapCapacity + 2];
  int ns = 0, nt = 0;
  s_cuts[ns++] = 0.0;
  t_cuts[nt++] = 0.0;
  for (int k = 0; k < res.overlap_count; ++k) {
    s_cuts[ns++] = overlaps[k].s0;
    s_cuts[ns++] = overlaps[k].s1;
    t_cuts[nt++] = overlaps[k].t0;
    t_cuts[nt++] = overlaps[k].t1;
  }
  s_cuts[ns++] = 1.0;
  t_cuts[nt++] = 1.0;
  std::sort(s_cuts, s_cuts + ns);
  std::sort(t_cuts, t_cuts + nt);
  static thread_local PiecePair cand[kMaxCandidates];
  static thread_local int cluster[kMaxCandidates];
  int cand_count = 0;
  for (int i = 0; i + 1 < ns; ++i) {
    for (int j = 0; j + 1 < nt; ++j) {
      const double s0 = s_cuts[i], s1 = s_cuts[i + 1], t0 = t_cuts[j], t1 = t_cuts[j + 1];
      if (s1 <= s0 || t1 <= t0) continue;
      bool is_overlap = false;
      for (int k = 0; k < res.overlap_count; ++k)
        is_overlap = is_overlap || in_overlap(overlaps[k], 0.5 * (s0 + s1), 0.5 * (t0 + t1), 0.0);
      if (is_overlap) continue;
      const Status st = clip_pairs(cx, {s0, s1, t0, t1, false, false}, cand, cand_count);
      if (st != Status::ok) {
        res.status = st;
        res.iterations = cx.iterations;
        return res;
      }
    }
  }

  // 3. One point per cluster: an end-point hit inside it if there is one (exact),
  //    otherwise the polished touch or crossing.
  const double on_curve = 4 * cx.noise;
  auto residual = [&](double s, double t) { return norm(curve_point(P, s) - curve_point(Q, t)); };
  int count = 0;
  auto add = [&](double s, double t, bool touching) {
    for (int k = 0; k < res.overlap_count; ++k)
      if (in_overlap(overlaps[k], s, t, cx.tol)) return;
    const double sine = sine_between(curve_jet(P, s).d1, curve_jet(Q, t).d1);
    const CurvePoint point{s, t, touching || sine <= kTangentSine};
    // A point already reported stands for this one if the curves stay within rounding
    // noise of each other between the two: double precision cannot tell them apart (a
    // crossing at a tiny angle, or a touch, reached from two clusters). Keep the better.
    // Three points between tell: one alone can be a third meeting point (curves with a
    // joint at each end that touch halfway, at equal parameters).
    auto together = [&](const CurvePoint& a) {
      for (const double f : {0.25, 0.5, 0.75})
        if (residual(a.s + f * (s - a.s), a.t + f * (t - a.t)) > on_curve) return false;
      return true;
    };
    for (int k = 0; k < count; ++k) {
      CurvePoint& old = points[k];
      const bool near = std::fabs(old.s - s) <= cx.tol && std::fabs(old.t - t) <= cx.tol;
      if (near || together(old)) {
        const bool tangent = old.tangent || point.tangent;
        if (residual(s, t) < residual(old.s, old.t)) old = point;
        old.tangent = tangent;
        return;
      }
    }
    if (count < capacity) points[count++] = point;
  };
  bool hit_used[kMaxEndPointHits] = {};
  // Clusters of near pieces (step 2) where no exact point is found are clipped again to
  // rounding level, in a second round: an exact touch there can be singular for both
  // Newton systems (an edge seen edge-on, folded onto a line, touching another line at
  // its fold), which clipping still finds.
  static thread_local PiecePair retry[kMaxCandidates];
  int retry_count = 0;
  for (int round = 0; round < 2; ++round) {
    if (round == 1) {
      if (retry_count == 0) break;
      cx.near = cx.noise;
      cand_count = 0;
      for (int r = 0; r < retry_count; ++r) {
        const Status st = clip_pairs(cx, retry[r], cand, cand_count);
        if (st != Status::ok) {
          res.status = st;
          res.iterations = cx.iterations;
          return res;
        }
      }
    }
    const int groups = cluster_candidates(cand, cand_count, cx.tol, cluster);
    for (int g = 0; g < groups; ++g) {
      PiecePair box{1.0, 0.0, 1.0, 0.0, false, false};
      for (int i = 0; i < cand_count; ++i) {
        if (cluster[i] != g) continue;
        box.s0 = std::min(box.s0, cand[i].s0);
        box.s1 = std::max(box.s1, cand[i].s1);
        box.t0 = std::min(box.t0, cand[i].t0);
        box.t1 = std::max(box.t1, cand[i].t1);
        box.touching = box.touching || cand[i].touching;
        box.near = box.near || cand[i].near;
      }
      // Newton may wander within the cluster's reach (its size, at least the tolerance).
      const double rs = std::max(box.s1 - box.s0, cx.tol), rt = std::max(box.t1 - box.t0, cx.tol);
      const PiecePair reach{std::max(0.0, box.s0 - rs), std::min(1.0, box.s1 + rs),
                            std::max(0.0, box.t0 - rt), std::min(1.0, box.t1 + rt), box.touching, box.near};
      int hit = -1;
      for (int h = 0; h < hit_count && hit < 0; ++h)
        if (hits[h].exact && hits[h].s >= reach.s0 && hits[h].s <= reach.s1 && hits[h].t >= reach.t0 &&
            hits[h].t <= reach.t1)
          hit = h;
      if (hit >= 0) {
        hit_used[hit] = true;
        add(hits[hit].s, hits[hit].t, box.touching);
        continue;
      }
      // Pieces that ended coinciding within noise (or near each other) are most likely a
      // touch; try that system first there, the crossing system first elsewhere
      // (small-angle crossings also end as coinciding pieces, and have no parallel-tangent
      // point to converge to).
      const double s = 0.5 * (box.s0 + box.s1), t = 0.5 * (box.t0 + box.t1);
      bool found = false;
      for (int attempt = 0; attempt < 2 && !found; ++attempt) {
        const bool touch = (attempt == 0) == (box.touching || box.near);
        double ps = s, pt = t;
        found = touch ? polish_touch(cx, ps, pt, reach) : polish_crossing(cx, ps, pt, reach);
        if (found) add(ps, pt, touch);
      }
      // Neither system converged (e.g. curves osculating to higher order): the cluster's
      // middle stands for it only if the curves really meet there within rounding.
      if (!found && residual(s, t) <= on_curve) {
        add(s, t, true);
        found = true;
      }
      // A near cluster holding an end point that lies on the other curve within
      // `coincident` only, next to that curve's own end (within twice the distance), is
      // two curves running into one joint (a B-spline's next piece drawn from an edge
      // that coincides with it in the view, mirrored arcs' ends side by side): a
      // crossing found there would cut pieces shorter than that from both curves' ends,
      // and clipped to rounding level such near-parallel pieces shrink only linearly
      // (200 to 600 steps a pair: half of the pairs' time in a DIN mount's top view). An
      // end lying on the other curve away from its ends (a silhouette ending on an
      // edge) is clipped on: the crossing there splits the other curve where visibility
      // can change.
      auto near_end = [&](const BezierCurve2& c, double u) {
        const Point2 p = curve_point(c, u);
        return std::min(norm(p - c.control_point(0)), norm(p - c.control_point(c.n))) <= 2 * cx.coincident;
      };
      bool joint = false;
      for (int h = 0; h < hit_count && !joint; ++h)
        joint = hits[h].s >= reach.s0 && hits[h].s <= reach.s1 && hits[h].t >= reach.t0 && hits[h].t <= reach.t1 &&
                near_end(P, hits[h].s) && near_end(Q, hits[h].t);
      if (!found && box.near && !joint) retry[retry_count++] = {box.s0, box.s1, box.t0, box.t1, false, false};
    }
  }
  for (int h = 0; h < hit_count; ++h)
    if (!hit_used[h] && hits[h].exact) add(hits[h].s, hits[h].t, false);

  std::sort(points, points + count, [](const CurvePoint& a, const CurvePoint& b) { return a.s < b.s; });
  res.point_count = count;
  res.iterations = cx.iterations;
  return res;
}

}  // namespace illustrator
