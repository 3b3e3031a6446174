// Silhouettes (contour generators) of rational patches in an orthographic view
// (DESIGN.md, "Silhouettes"), traced inside the face's trim loops and written as 3D
// cubic Hermite segments within a stated tolerance.
//
// On a patch H(s, t) (homogeneous), the contour for the view direction d is the zero set
// of g(s, t) = det[E, H, H_s, H_t] with E = (d, 0): a polynomial of degree
// (3m - 1, 3n - 1) in Bernstein form, formed exactly from products of the patch's
// Bernstein functions. It is traced on [0, 1]^2 from its roots on the four sides (and
// from sign changes on an interior grid, for closed loops) by predictor-corrector steps.
// A side on which g vanishes is a contour line itself (an iso-line: a cylinder's
// generator where the patch ends on it); so is a traced curve of constant s or t. Those
// are returned as iso-lines, for the caller to write exactly as the patch's own
// iso-curves.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "bernstein.hpp"
#include "parameter_map.hpp"
#include "patch.hpp"
#include "roots.hpp"

namespace illustrator {

constexpr int kMaxContourDegree = 3 * kMaxPatchDegree - 1;

// Tracing: largest step (in patch parameters, which span [0, 1]), the turn of the
// tangent per step (radians, 8 degrees) beyond which the step is halved, the smallest
// step halving goes to, Newton corrector iterations, and a step cap per curve (a curve
// of MAX_STEP steps crosses the square 20 times over in it).
constexpr double kTraceMaxStep = 0.05;
constexpr double kTraceMaxTurn = 8.0 * 3.14159265358979323846 / 180.0;
constexpr double kTraceMinStep = 1e-9;
constexpr int kCorrectorSteps = 6;
constexpr int kMaxTraceSteps = 20000;

// A Newton correction smaller than this (in parameters) has converged.
constexpr double kCorrectorConverged = 1e-15;

// Roots of g on a side within this (in the side's parameter) are one root; the roots
// are start points of tracing, polished again by the corrector.
constexpr double kSideRootTol = 1e-13;

// A traced curve ending within this (parameters) of another start point on a side used
// that start point: the same curve seen from its other end.
constexpr double kSameStart = 1e-6;

// A contour point whose parameters agree with an iso-line's within this is on it; a
// traced curve whose s (or t) varies less than this is that iso-line.
constexpr double kIsoTolerance = 1e-9;

// A point this close to a side of the square counts as on it (orienting the first step
// inward).
constexpr double kOnSide = 1e-12;

// Closed contours inside a patch are searched for on a grid of this many cells per side.
constexpr int kLoopGrid = 8;

// A loop seed closer than this (in parameters) to a contour already traced, or to a side
// that is a contour line, is that contour again: a grid cell a traced curve only grazes
// between two of its points still holds a sign change of g. Seeding there would trace
// the same curve twice (drawn twice, chained back and forth), or walk along a collapsed
// side (a sphere's pole) where g is rounding noise of either sign.
constexpr double kLoopSeedClearance = 2e-3;

// Bisection steps locating where a contour or an iso-line crosses a trim loop (2^-40 of
// the step it lies in), and samples along an iso-line for its trim test.
constexpr int kTrimBisection = 40;
constexpr int kIsoTrimSamples = 32;

// Hermite fitting: an interval is halved while the contour's point at its middle lies
// farther than the tolerance from the cubic's. A smooth contour's error falls by about
// 16 per halving once the steps resolve it (cubic Hermite interpolation is fourth
// order); before that a halving may not help, by chance of where the middles fall. Where
// kHermiteMaxStalls halvings in a row each fail to halve the error, or the corrector
// moved the middle by more than the interval's length, the contour is not resolvable
// there (a singular point, or g at rounding level) and the segment is kept as it is and
// counted as over tolerance. Halving also ends at kHermiteMinStep in parameters and
// after kHermiteMaxDepth halvings of a traced step.
constexpr double kHermiteMinStep = 1e-9;
constexpr int kHermiteMaxDepth = 16;
constexpr double kHermiteMinGain = 0.5;
constexpr int kHermiteMaxStalls = 3;

// Joining traced steps: the tracer's steps follow its own accuracy, not the cubic's, and
// one cubic often spans several (a sphere's outline in an oblique view was 102 cubics,
// one a step). A span of at most kMaxJoinedSteps steps is one cubic where its end
// tangents turn by less than 90 degrees (a cubic follows a quarter circle only to 2.7e-4
// of its radius), and every traced point inside it and the contour's point at the middle
// of each step lie within kJoinFraction of the tolerance of the cubic, in order along it.
// Their foot points on the cubic take kFootSteps Newton steps from the parameter in
// proportion to the span's chord lengths: a distance found so is never below the true
// one.
// kJoinFraction of the tolerance, not the tolerance itself: a silhouette's visibility
// ray leaves its point tangent to the surface, and from a point d inside a surface of
// radius R it crosses the surface sqrt(2 R d) away, which must stay within the graze
// reach (1e-3 of the scene's diagonal, hlr.py OWN_FACE_DISTANCE) for the crossing to
// count as the point's own. On a sphere alone in its scene (R = diagonal / (2 sqrt 3)),
// d = 1e-5 of the diagonal (the drawing tolerance) gives 2.4e-3 of the diagonal, and hid
// parts of its outline; 1e-2 of it gives 2.4e-4.
constexpr int kMaxJoinedSteps = 32;
constexpr int kFootSteps = 8;
constexpr double kJoinFraction = 1e-2;

// g vanishing within this many units of rounding of its size (times its degree) is zero.
constexpr double kContourNoise = 64.0;

struct Param {
  double s = 0, t = 0;
};
inline Param operator+(Param a, Param b) { return {a.s + b.s, a.t + b.t}; }
inline Param operator-(Param a, Param b) { return {a.s - b.s, a.t - b.t}; }
inline Param operator*(double k, Param a) { return {k * a.s, k * a.t}; }
inline double dot(Param a, Param b) { return a.s * b.s + a.t * b.t; }
inline double norm(Param a) { return std::sqrt(dot(a, a)); }
inline double max_abs(Param a) { return std::max(std::fabs(a.s), std::fabs(a.t)); }

// g(s, t) on [0, 1]^2, coefficients row-major (i along s).
class ContourPolynomial {
 public:
  int M = 0, N = 0;
  std::vector<double> g;
  double scale = 0.0;  // max |coefficient|

  double at(int i, int j) const { return g[std::size_t(i) * (N + 1) + j]; }

  double value(Param p) const {
    double f, fs, ft;
    evaluate(p, f, fs, ft);
    return f;
  }

  // Value and gradient.
  void evaluate(Param p, double& f, double& fs, double& ft) const {
    double bs[kMaxContourDegree + 1], dbs[kMaxContourDegree + 1];
    double bt[kMaxContourDegree + 1], dbt[kMaxContourDegree + 1];
    bernstein_basis<kMaxContourDegree>(M, p.s, bs, dbs);
    bernstein_basis<kMaxContourDegree>(N, p.t, bt, dbt);
    f = fs = ft = 0.0;
    for (int i = 0; i <= M; ++i) {
      const double* row = g.data() + std::size_t(i) * (N + 1);
      double r = 0.0, q = 0.0;
      for (int j = 0; j <= N; ++j) {
        r += row[j] * bt[j];
        q += row[j] * dbt[j];
      }
      f += bs[i] * r;
      fs += dbs[i] * r;
      ft += bs[i] * q;
    }
  }

  // Newton steps along the gradient onto g = 0.
  Param correct(Param p) const {
    for (int k = 0; k < kCorrectorSteps; ++k) {
      double f, fs, ft;
      evaluate(p, f, fs, ft);
      const double gg = fs * fs + ft * ft;
      if (gg == 0.0) break;
      const Param step{f / gg * fs, f / gg * ft};
      p = p - step;
      if (max_abs(step) <= kCorrectorConverged) break;
    }
    return p;
  }

  // Unit tangent of the zero set at p (the gradient turned a quarter), or false where
  // the gradient vanishes.
  bool tangent(Param p, Param& out) const {
    double f, fs, ft;
    evaluate(p, f, fs, ft);
    const double len = std::sqrt(fs * fs + ft * ft);
    if (len == 0.0 || !std::isfinite(len)) return false;
    out = {-ft / len, fs / len};
    return true;
  }
};

namespace detail {

// Product of two bivariate polynomials in scaled Bernstein form (coefficient times
// C(m, i) C(n, j)): a plain 2D convolution, accumulated into out (degree sum).
inline void scaled_product_add(const double* a, int ma, int na, const double* b, int mb, int nb,
                               double sign, double* out) {
  const int no = na + nb + 1;
  for (int i = 0; i <= mb; ++i)
    for (int j = 0; j <= nb; ++j) {
      const double k = sign * b[i * (nb + 1) + j];
      if (k == 0.0) continue;
      for (int p = 0; p <= ma; ++p) {
        const double* ar = a + p * (na + 1);
        double* o = out + (i + p) * no + j;
        for (int q = 0; q <= na; ++q) o[q] += k * ar[q];
      }
    }
}

// Coordinate c of a homogeneous net as a scaled Bernstein grid of degree (m, n).
inline void scaled_grid(const double* net, int m, int n, int c, double* out) {
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= n; ++j)
      out[i * (n + 1) + j] = net[4 * (i * (n + 1) + j) + c] * binomial(m, i) * binomial(n, j);
}

}  // namespace detail

// g = det[(d, 0), H, H_s, H_t] of a homogeneous net H (m+1, n+1, 4). Expanded along H:
// g = sum_a H_a L_a, where L_a is d's combination of the 2x2 minors of (H_s, H_t).
inline void contour_polynomial(const double* net, int m, int n, Vec3 d, ContourPolynomial& out) {
  const int M = 3 * m - 1, N = 3 * n - 1;
  out.M = M;
  out.N = N;
  out.g.assign(std::size_t(M + 1) * (N + 1), 0.0);
  // Scaled grids of H (m, n), H_s (m-1, n), H_t (m, n-1).
  std::vector<double> work;
  const std::size_t h_size = std::size_t(m + 1) * (n + 1), s_size = std::size_t(m) * (n + 1),
                    t_size = std::size_t(m + 1) * n;
  const int Mm = 2 * m - 1, Mn = 2 * n - 1;
  const std::size_t minor_size = std::size_t(Mm + 1) * (Mn + 1);
  work.assign(4 * (h_size + s_size + t_size) + 6 * minor_size + 4 * minor_size, 0.0);
  double* H = work.data();
  double* Hs = H + 4 * h_size;
  double* Ht = Hs + 4 * s_size;
  double* minors = Ht + 4 * t_size;
  double* L = minors + 6 * minor_size;
  for (int c = 0; c < 4; ++c) {
    detail::scaled_grid(net, m, n, c, H + c * h_size);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j <= n; ++j) {
        const double diff = net[4 * ((i + 1) * (n + 1) + j) + c] - net[4 * (i * (n + 1) + j) + c];
        Hs[c * s_size + i * (n + 1) + j] = m * diff * binomial(m - 1, i) * binomial(n, j);
      }
    for (int i = 0; i <= m; ++i)
      for (int j = 0; j < n; ++j) {
        const double diff = net[4 * (i * (n + 1) + j + 1) + c] - net[4 * (i * (n + 1) + j) + c];
        Ht[c * t_size + i * n + j] = n * diff * binomial(m, i) * binomial(n - 1, j);
      }
  }
  // Minors Hs_b Ht_c - Hs_c Ht_b for b < c, indexed by pair.
  int pair_index[4][4] = {};
  int k = 0;
  for (int b = 0; b < 4; ++b)
    for (int c = b + 1; c < 4; ++c) {
      pair_index[b][c] = k;
      double* out_minor = minors + k * minor_size;
      detail::scaled_product_add(Hs + b * s_size, m - 1, n, Ht + c * t_size, m, n - 1, 1.0, out_minor);
      detail::scaled_product_add(Hs + c * s_size, m - 1, n, Ht + b * t_size, m, n - 1, -1.0, out_minor);
      ++k;
    }
  const double E[4] = {d.x, d.y, d.z, 0.0};
  // Laplace along the H row (row 1): g = sum_a (-1)^(1+a) H_a det3(E, Hs, Ht; cols != a),
  // det3 = E_c0 M_c1c2 - E_c1 M_c0c2 + E_c2 M_c0c1 over the other columns c0 < c1 < c2.
  for (int a = 0; a < 4; ++a) {
    int cols[3], q = 0;
    for (int c = 0; c < 4; ++c)
      if (c != a) cols[q++] = c;
    const double sign = (a % 2 == 0) ? -1.0 : 1.0;
    const double w[3] = {E[cols[0]], -E[cols[1]], E[cols[2]]};
    const int minor_of[3] = {pair_index[cols[1]][cols[2]], pair_index[cols[0]][cols[2]],
                             pair_index[cols[0]][cols[1]]};
    double* La = L + a * minor_size;
    for (int r = 0; r < 3; ++r) {
      if (w[r] == 0.0) continue;
      const double* mr = minors + minor_of[r] * minor_size;
      for (std::size_t x = 0; x < minor_size; ++x) La[x] += sign * w[r] * mr[x];
    }
    detail::scaled_product_add(H + a * h_size, m, n, La, Mm, Mn, 1.0, out.g.data());
  }
  out.scale = 0.0;
  for (int i = 0; i <= M; ++i)
    for (int j = 0; j <= N; ++j) {
      double& v = out.g[std::size_t(i) * (N + 1) + j];
      v /= binomial(M, i) * binomial(N, j);
      out.scale = std::max(out.scale, std::fabs(v));
    }
}

// ---- Tracing in [0, 1]^2 ----

struct IsoLine {
  int axis;  // 0: s = value, 1: t = value
  double value;
};

struct PatchContours {
  std::vector<std::vector<Param>> curves;  // traced polylines, corrected onto g = 0
  std::vector<IsoLine> iso;
};

namespace detail {

inline bool outside_square(Param p) { return p.s < 0.0 || p.s > 1.0 || p.t < 0.0 || p.t > 1.0; }

// A tangent at a boundary point, oriented into the square.
inline Param inward(Param p, Param tangent) {
  Param in{0.0, 0.0};
  if (p.s <= kOnSide) in.s = 1.0;
  else if (p.s >= 1 - kOnSide) in.s = -1.0;
  if (p.t <= kOnSide) in.t = 1.0;
  else if (p.t >= 1 - kOnSide) in.t = -1.0;
  return dot(tangent, in) >= 0 ? tangent : -1.0 * tangent;
}

// Where the contour leaves the square between p (inside) and q (outside): the crossing
// of the segment with the square, projected onto g = 0 along that side.
inline Param exit_point(const ContourPolynomial& g, Param p, Param q) {
  double f = 1.0;
  if (q.s < 0.0) f = std::min(f, p.s / (p.s - q.s));
  else if (q.s > 1.0) f = std::min(f, (1.0 - p.s) / (q.s - p.s));
  if (q.t < 0.0) f = std::min(f, p.t / (p.t - q.t));
  else if (q.t > 1.0) f = std::min(f, (1.0 - p.t) / (q.t - p.t));
  Param x = p + f * (q - p);
  const bool fixed_s = x.s <= kOnSide || x.s >= 1 - kOnSide;
  double& fixed = fixed_s ? x.s : x.t;
  double& free = fixed_s ? x.t : x.s;
  fixed = std::round(fixed);
  for (int k = 0; k < kCorrectorSteps; ++k) {
    double v, vs, vt;
    g.evaluate(x, v, vs, vt);
    const double dv = fixed_s ? vt : vs;
    if (dv == 0.0) break;
    free = std::min(1.0, std::max(0.0, free - v / dv));
  }
  return x;
}

// Predictor-corrector steps from p0 until the curve leaves the square, closes (a loop
// started inside), or reaches a point where the gradient vanishes.
inline void trace(const ContourPolynomial& g, Param p0, bool closed_start, std::vector<Param>& points) {
  points.clear();
  Param tangent;
  if (!g.tangent(p0, tangent)) return;
  if (!closed_start) tangent = inward(p0, tangent);
  points.push_back(p0);
  Param p = p0;
  double h = kTraceMaxStep;
  for (int step = 0; step < kMaxTraceSteps; ++step) {
    const Param q = g.correct(p + h * tangent);
    Param t_new;
    if (!g.tangent(q, t_new)) break;
    if (dot(t_new, tangent) < 0) t_new = -1.0 * t_new;
    const double moved = norm(q - p);
    const double turn = std::acos(std::max(-1.0, std::min(1.0, dot(t_new, tangent))));
    if ((turn > kTraceMaxTurn || moved > 2 * h) && h > kTraceMinStep) {
      h *= 0.5;
      continue;
    }
    if (outside_square(q)) {
      points.push_back(exit_point(g, p, q));
      return;
    }
    points.push_back(q);
    if (closed_start && points.size() > 3 && norm(q - p0) <= h) {
      points.back() = p0;
      return;
    }
    tangent = t_new;
    p = q;
    if (turn < 0.25 * kTraceMaxTurn) h = std::min(kTraceMaxStep, 1.5 * h);
  }
  if (points.size() < 2) points.clear();
}

// Distance from p to the polyline c (in parameters).
inline double distance_to_polyline(Param p, const std::vector<Param>& c) {
  double best = c.empty() ? HUGE_VAL : norm(p - c[0]);
  for (std::size_t k = 1; k < c.size(); ++k) {
    const Param a = c[k - 1], ab = c[k] - c[k - 1];
    const double len2 = dot(ab, ab);
    const double u = len2 > 0.0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, norm(p - (a + u * ab)));
  }
  return best;
}

// Contours that never reach the sides: seeded where g changes sign along an inner grid
// line (a closed contour larger than a cell crosses one; the sides' crossings are the
// traced curves' starts), inside a cell no traced curve passes through, away from the
// contours already known and from the sides that are contour lines.
inline void closed_loops(const ContourPolynomial& g, const std::vector<IsoLine>& iso,
                         std::vector<std::vector<Param>>& curves) {
  constexpr int n = kLoopGrid;
  double values[n + 1][n + 1];
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) values[i][j] = g.value({double(i) / n, double(j) / n});
  bool visited[n][n] = {};
  auto mark = [&](const std::vector<Param>& c) {
    for (const Param& p : c) {
      const int i = std::clamp(int(p.s * n), 0, n - 1), j = std::clamp(int(p.t * n), 0, n - 1);
      visited[i][j] = true;
    }
  };
  for (const auto& c : curves) mark(c);
  auto known = [&](Param p) {
    for (const IsoLine& l : iso)
      if (std::fabs((l.axis == 0 ? p.s : p.t) - l.value) <= kLoopSeedClearance) return true;
    for (const auto& c : curves)
      if (distance_to_polyline(p, c) <= kLoopSeedClearance) return true;
    return false;
  };
  std::vector<Param> loop;
  for (int i = 0; i < n; ++i)
    for (int j = 1; j < n; ++j) {
      if (visited[i][j]) continue;
      const double a = values[i][j], b = values[i + 1][j];
      if (!(a * b < 0)) continue;
      double lo = double(i) / n, hi = double(i + 1) / n;
      const double t = double(j) / n;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        ((g.value({mid, t}) > 0) == (a > 0) ? lo : hi) = mid;
      }
      const Param seed{0.5 * (lo + hi), t};
      if (known(seed)) continue;
      trace(g, seed, true, loop);
      if (loop.size() > 2) {
        mark(loop);
        curves.push_back(loop);
      }
    }
}

}  // namespace detail

// Contour curves of one patch in its parameters, and the patch sides or traced curves
// that are iso-lines. `reference` is the size g would have on a patch seen face on (its
// coordinates cubed): g vanishing against it means the patch is seen edge-on everywhere,
// and its edges are its outline.
inline void trace_patch(const ContourPolynomial& g, double reference, PatchContours& out) {
  out.curves.clear();
  out.iso.clear();
  const double noise = kContourNoise * 2.220446049250313e-16 * std::max(g.scale, reference) *
                       double(g.M + 1 + g.N + 1);
  bool all_small = true, all_pos = true, all_neg = true;
  for (double v : g.g) {
    all_small = all_small && std::fabs(v) <= noise;
    all_pos = all_pos && v > noise;
    all_neg = all_neg && v < -noise;
  }
  if (all_small || all_pos || all_neg) return;
  // Sides: (axis of the fixed parameter, its value); t = 0 and t = 1 run along s.
  std::vector<Param> starts;
  double side[kMaxContourDegree + 1], roots[kMaxContourDegree + 1];
  for (int sd = 0; sd < 4; ++sd) {
    const int axis = sd < 2 ? 1 : 0;  // t = 0, t = 1, s = 0, s = 1
    const double value = (sd % 2 == 0) ? 0.0 : 1.0;
    const int deg = axis == 1 ? g.M : g.N;
    double biggest = 0.0;
    for (int k = 0; k <= deg; ++k) {
      side[k] = axis == 1 ? g.at(k, value == 0.0 ? 0 : g.N) : g.at(value == 0.0 ? 0 : g.M, k);
      biggest = std::max(biggest, std::fabs(side[k]));
    }
    if (biggest <= noise) {
      out.iso.push_back({axis, value});
      continue;
    }
    const RootsResult r = bernstein_roots(side, deg, kSideRootTol, false, kDefaultMaxIterations, roots);
    for (int k = 0; k < r.count; ++k)
      starts.push_back(axis == 1 ? Param{roots[k], value} : Param{value, roots[k]});
  }
  auto on_iso_side = [&](Param p) {
    for (const IsoLine& l : out.iso)
      if (std::fabs((l.axis == 0 ? p.s : p.t) - l.value) <= kIsoTolerance) return true;
    return false;
  };
  std::vector<bool> used(starts.size(), false);
  std::vector<std::vector<Param>> curves;
  std::vector<Param> curve;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    if (used[k] || on_iso_side(starts[k])) continue;
    used[k] = true;
    detail::trace(g, starts[k], false, curve);
    if (curve.empty()) continue;
    const Param end = curve.back();
    for (std::size_t j = 0; j < starts.size(); ++j)
      if (!used[j] && max_abs(starts[j] - end) <= kSameStart) used[j] = true;
    curves.push_back(curve);
  }
  detail::closed_loops(g, out.iso, curves);
  // g on the iso-line s = value (axis 0) or t = value (axis 1), all zero within noise?
  auto vanishes_along = [&](int axis, double value) {
    double b[kMaxContourDegree + 1], db[kMaxContourDegree + 1];
    bernstein_basis<kMaxContourDegree>(axis == 0 ? g.M : g.N, value, b, db);
    const int along = axis == 0 ? g.N : g.M, across = axis == 0 ? g.M : g.N;
    for (int k = 0; k <= along; ++k) {
      double v = 0.0;
      for (int i = 0; i <= across; ++i) v += b[i] * (axis == 0 ? g.at(i, k) : g.at(k, i));
      if (std::fabs(v) > noise) return false;
    }
    return true;
  };
  for (auto& c : curves) {
    double lo[2] = {c[0].s, c[0].t}, hi[2] = {c[0].s, c[0].t};
    for (const Param& p : c) {
      lo[0] = std::min(lo[0], p.s), hi[0] = std::max(hi[0], p.s);
      lo[1] = std::min(lo[1], p.t), hi[1] = std::max(hi[1], p.t);
    }
    // A trace that barely moved (from a corner where two sides' roots meet, straight out
    // of the square) is no line; taken for an iso-line it would be a whole spurious
    // silhouette along a knot line. A trace along an iso-line is that iso-line, exactly,
    // only where g vanishes along all of it (a cylinder's generator).
    if (hi[0] - lo[0] <= kIsoTolerance && hi[1] - lo[1] <= kIsoTolerance) continue;
    bool iso_line = false;
    for (int axis = 0; axis < 2 && !iso_line; ++axis) {
      if (hi[axis] - lo[axis] > kIsoTolerance) continue;
      double mean = 0.0;
      for (const Param& p : c) mean += axis == 0 ? p.s : p.t;
      mean /= double(c.size());
      if (vanishes_along(axis, mean)) {
        out.iso.push_back({axis, mean});
        iso_line = true;
      }
    }
    if (!iso_line) out.curves.push_back(std::move(c));
  }
}

// ---- Cut to the trim loops, fitted as 3D cubics ----

// One face's patch as the tracer needs it.
struct ContourPatch {
  const double* net;
  int m, n;
  int face;
  ParameterMap u_map, v_map;
};

// A cubic Bezier segment in 3D (Cartesian control points).
struct Cubic3 {
  Vec3 p[4];
};

// An iso-line piece inside the trim loops: axis (0: s fixed), value, and the interval of
// the free parameter.
struct IsoPiece {
  int axis;
  double value, lo, hi;
};

struct ContourResult {
  std::vector<Cubic3> segments;
  std::vector<IsoPiece> iso;
  int over_tolerance = 0;  // Hermite segments kept past the refinement limits
  double worst_error = 0.0;  // the largest midpoint error among them
};

namespace detail {

inline Vec3 bezier_point(const Cubic3& c, double u) {
  const double a = 1 - u;
  return (a * a * a) * c.p[0] + (3 * a * a * u) * c.p[1] + (3 * a * u * u) * c.p[2] + (u * u * u) * c.p[3];
}

// A contour point with what a Hermite segment needs of it: the patch's jet there and
// the contour's unit tangent in parameters (`tangent` false where g's gradient vanishes).
struct ContourEnd {
  Param at;
  PatchJet jet;
  Param direction;
  bool tangent;
};

inline ContourEnd contour_end(const ContourPatch& P, const ContourPolynomial& g, Param p) {
  ContourEnd e{p, patch_jet(P.net, P.m, P.n, p.s, p.t), {}, false};
  e.tangent = g.tangent(p, e.direction);
  return e;
}

// The cubic Hermite segment between contour points a and b: 3D tangents from the
// contour's parameter tangents (scaled to the step, oriented along it; the step's
// direction where the contour has none).
inline Cubic3 hermite(const ContourEnd& a, const ContourEnd& b) {
  const Param step = b.at - a.at;
  const double len = norm(step);
  Vec3 d[2];
  const ContourEnd* ends[2] = {&a, &b};
  for (int e = 0; e < 2; ++e) {
    Param t = ends[e]->tangent ? ends[e]->direction : (1.0 / std::max(len, 1e-300)) * step;
    t = len * t;
    if (dot(t, step) < 0) t = -1.0 * t;
    d[e] = t.s * ends[e]->jet.du + t.t * ends[e]->jet.dv;
  }
  return {{a.jet.p, a.jet.p + (1.0 / 3.0) * d[0], b.jet.p - (1.0 / 3.0) * d[1], b.jet.p}};
}

inline Vec3 bezier_tangent(const Cubic3& c, double u) {
  const double a = 1 - u;
  return (3 * a * a) * (c.p[1] - c.p[0]) + (6 * a * u) * (c.p[2] - c.p[1]) + (3 * u * u) * (c.p[3] - c.p[2]);
}

inline Vec3 bezier_second(const Cubic3& c, double u) {
  return (6 * (1 - u)) * (c.p[2] - 2.0 * c.p[1] + c.p[0]) + (6 * u) * (c.p[3] - 2.0 * c.p[2] + c.p[1]);
}

// The parameter of the cubic's point nearest q, by Newton on (c(u) - q) . c'(u) = 0 from
// u, kept in [0, 1].
inline double foot_on_cubic(const Cubic3& c, Vec3 q, double u) {
  for (int step = 0; step < kFootSteps; ++step) {
    const Vec3 r = bezier_point(c, u) - q, d1 = bezier_tangent(c, u);
    const double slope = dot(d1, d1) + dot(r, bezier_second(c, u));
    if (!(slope > 0.0)) break;
    u = std::clamp(u - dot(r, d1) / slope, 0.0, 1.0);
  }
  return u;
}

// The run's traced points (with their jets and tangents, for the joined cubics) and the
// contour's points at the middles of its steps, in 3D; each evaluated once per run.
struct RunPoints {
  std::vector<ContourEnd> at;
  std::vector<Vec3> middle;
};

// The cubic joining contour points a and b across several traced steps: the contour's
// 3D unit tangents at both ends, at the length that fits a circular arc turning by the
// angle between them (a third of the chord over cos^2 of a quarter of that angle: the arc's
// (4/3) tan(angle / 4) R). With a third of the chord instead, the cubic misses an arc of
// 0.15 rad by 4e-6 of its radius (fourth order), with the fitted length by 2e-10 (sixth
// order). `hermite`'s tangents (a third of the chord in parameters) missed a sphere's
// outline across two steps (8.6 degrees) by 2e-6 of its radius, and so joined almost
// nothing within kJoinFraction of the tolerance.
inline Cubic3 hermite_span(const ContourEnd& a, const ContourEnd& b) {
  const Cubic3 c = hermite(a, b);
  const Vec3 da = c.p[1] - c.p[0], db = c.p[3] - c.p[2];
  const double la = length(da), lb = length(db);
  if (!(la > 0.0 && lb > 0.0)) return c;
  const double turn = std::clamp(dot(da, db) / (la * lb), -1.0, 1.0);
  const double reach = 2.0 * length(c.p[3] - c.p[0]) / (3.0 * (1.0 + std::sqrt(0.5 * (1.0 + turn))));
  return {{c.p[0], c.p[0] + (reach / la) * da, c.p[3] - (reach / lb) * db, c.p[3]}};
}

// Is the span run[k .. j] (j > k + 1) within the tolerance as one cubic c (see
// kMaxJoinedSteps)?
inline bool span_fits(const Cubic3& c, const RunPoints& pts, const std::vector<Param>& run, std::size_t k,
                      std::size_t j, double tolerance) {
  if (dot(bezier_tangent(c, 0.0), bezier_tangent(c, 1.0)) <= 0.0) return false;
  double total = 0.0;
  for (std::size_t i = k; i < j; ++i) total += norm(run[i + 1] - run[i]);
  if (!(total > 0.0)) return false;
  double chord = 0.0, last = 0.0;
  for (std::size_t i = k; i < j; ++i) {
    const double step = norm(run[i + 1] - run[i]) / total;
    const double u_mid = foot_on_cubic(c, pts.middle[i], last + 0.5 * step);
    if (length(bezier_point(c, u_mid) - pts.middle[i]) > tolerance || u_mid < last) return false;
    chord += step;
    if (i + 1 == j) break;
    const Vec3 q = pts.at[i + 1].jet.p;
    const double u = foot_on_cubic(c, q, chord);
    if (length(bezier_point(c, u) - q) > tolerance || u < u_mid) return false;
    last = u;
  }
  return true;
}

// Cubic segments through the run's points: consecutive steps joined into one cubic
// where it fits (kMaxJoinedSteps); a single step halved until the contour's middle lies
// within tolerance of the cubic's middle (bounded: see kHermiteMaxDepth).
inline void hermite_run(const ContourPatch& P, const ContourPolynomial& g, const std::vector<Param>& run,
                        double tolerance, ContourResult& out) {
  struct Item {
    ContourEnd a, b;
    int depth;
    double parent_error;
    int stalls;  // halvings in a row that did not halve the error
  };
  const double infinity = std::numeric_limits<double>::infinity();
  std::vector<Item> stack;
  RunPoints pts;
  for (std::size_t i = 0; i < run.size(); ++i) {
    pts.at.push_back(contour_end(P, g, run[i]));
    if (i + 1 < run.size() && run.size() > 2) {  // only joins read the middles
      const Param mid = g.correct(0.5 * (run[i] + run[i + 1]));
      pts.middle.push_back(patch_jet(P.net, P.m, P.n, mid.s, mid.t).p);
    }
  }
  for (std::size_t k = 0; k + 1 < run.size(); ++k) {
    // The longest span from k that fits as one cubic, grown a step at a time.
    std::size_t joined = k + 1;
    Cubic3 joined_cubic{};
    for (std::size_t j = k + 2; j < run.size() && j <= k + kMaxJoinedSteps; ++j) {
      const Cubic3 c = hermite_span(pts.at[k], pts.at[j]);
      if (!span_fits(c, pts, run, k, j, kJoinFraction * tolerance)) break;
      joined = j;
      joined_cubic = c;
    }
    if (joined > k + 1) {
      out.segments.push_back(joined_cubic);
      k = joined - 1;
      continue;
    }
    stack.clear();
    stack.push_back({pts.at[k], pts.at[k + 1], 0, infinity, 0});
    while (!stack.empty()) {
      const Item it = stack.back();
      stack.pop_back();
      const Cubic3 c = hermite(it.a, it.b);
      const Param middle = 0.5 * (it.a.at + it.b.at);
      // The contour's point at the middle: the halves' shared end if they are made.
      const ContourEnd mid = contour_end(P, g, g.correct(middle));
      const double step = norm(it.b.at - it.a.at);
      const double error = length(mid.jet.p - bezier_point(c, 0.5));
      if (error > tolerance) {
        const int stalls = error > kHermiteMinGain * it.parent_error ? it.stalls + 1 : 0;
        const bool resolvable = norm(mid.at - middle) <= step && stalls < kHermiteMaxStalls;
        if (resolvable && step > kHermiteMinStep && it.depth < kHermiteMaxDepth) {
          // Later half first on the stack, so segments come out in order.
          stack.push_back({mid, it.b, it.depth + 1, error, stalls});
          stack.push_back({it.a, mid, it.depth + 1, error, stalls});
          continue;
        }
        ++out.over_tolerance;
        out.worst_error = std::max(out.worst_error, error);
      }
      out.segments.push_back(c);
    }
  }
}

}  // namespace detail

// Silhouette segments and iso-line pieces of one patch inside its face's trim loops.
// inside(face, u, v) is the trim test in the face's own parameters.
template <class Inside>
void patch_silhouettes(const ContourPatch& P, Vec3 direction, double tolerance, Inside&& inside,
                       ContourResult& out) {
  out.segments.clear();
  out.iso.clear();
  out.over_tolerance = 0;
  out.worst_error = 0.0;
  ContourPolynomial g;
  contour_polynomial(P.net, P.m, P.n, direction, g);
  double biggest = 0.0;
  for (int k = 0; k < 4 * (P.m + 1) * (P.n + 1); ++k) biggest = std::max(biggest, std::fabs(P.net[k]));
  PatchContours contours;
  trace_patch(g, biggest * biggest * biggest, contours);
  auto in = [&](Param p) { return inside(P.face, P.u_map.to_owner(p.s), P.v_map.to_owner(p.t)); };

  for (const IsoLine& l : contours.iso) {
    auto at = [&](double x) { return l.axis == 0 ? Param{l.value, x} : Param{x, l.value}; };
    bool flags[kIsoTrimSamples + 1];
    for (int k = 0; k <= kIsoTrimSamples; ++k) flags[k] = in(at(double(k) / kIsoTrimSamples));
    // Bisect between an inside sample and an outside one for the trim crossing.
    auto boundary = [&](double a, double b) {
      for (int k = 0; k < kTrimBisection; ++k) {
        const double mid = 0.5 * (a + b);
        (in(at(mid)) ? a : b) = mid;
      }
      return 0.5 * (a + b);
    };
    for (int k = 0; k <= kIsoTrimSamples;) {
      if (!flags[k]) {
        ++k;
        continue;
      }
      int e = k;
      while (e + 1 <= kIsoTrimSamples && flags[e + 1]) ++e;
      const double x0 = double(k) / kIsoTrimSamples, x1 = double(e) / kIsoTrimSamples;
      const double lo = k == 0 ? 0.0 : boundary(x0, double(k - 1) / kIsoTrimSamples);
      const double hi = e == kIsoTrimSamples ? 1.0 : boundary(x1, double(e + 1) / kIsoTrimSamples);
      if (hi > lo) out.iso.push_back({l.axis, l.value, lo, hi});
      k = e + 1;
    }
  }

  std::vector<Param> run;
  std::vector<std::uint8_t> flags;
  for (const auto& curve : contours.curves) {
    flags.resize(curve.size());
    for (std::size_t k = 0; k < curve.size(); ++k) flags[k] = in(curve[k]);
    // The trim crossing between curve points p_in (inside) and p_out, on the contour.
    auto crossing = [&](Param p_in, Param p_out) {
      double a = 0.0, b = 1.0;
      for (int k = 0; k < kTrimBisection; ++k) {
        const double mid = 0.5 * (a + b);
        (in(g.correct(p_in + mid * (p_out - p_in))) ? a : b) = mid;
      }
      return g.correct(p_in + (0.5 * (a + b)) * (p_out - p_in));
    };
    for (std::size_t k = 0; k < curve.size();) {
      if (!flags[k]) {
        ++k;
        continue;
      }
      std::size_t e = k;
      while (e + 1 < curve.size() && flags[e + 1]) ++e;
      run.clear();
      if (k > 0) run.push_back(crossing(curve[k], curve[k - 1]));
      run.insert(run.end(), curve.begin() + k, curve.begin() + e + 1);
      if (e + 1 < curve.size()) run.push_back(crossing(curve[e], curve[e + 1]));
      k = e + 1;
      if (run.size() < 2) continue;
      const std::size_t first = out.segments.size();
      detail::hermite_run(P, g, run, tolerance, out);
      // A run shorter than the tolerance (a contour running into a pole) is no line.
      double extent = 0.0;
      const Vec3 start = out.segments[first].p[0];
      for (std::size_t s = first; s < out.segments.size(); ++s)
        for (const Vec3& q : out.segments[s].p) extent = std::max(extent, length(q - start));
      if (extent <= tolerance) out.segments.resize(first);
    }
  }
}

}  // namespace illustrator
