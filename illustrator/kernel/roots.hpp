// Real roots of a Bernstein polynomial on [0, 1] by Bezier clipping (seed section 2;
// DESIGN.md "Bezier clipping of a function").
//
// The polynomial is given by double coefficients, and its roots are those of exactly
// that polynomial. Two phases:
//  1. Clip in double precision against the noise band |f| <= band, where band bounds
//     the rounding error of de Casteljau (n eps sum |c_k| B_k). Simple roots converge
//     quadratically to intervals below the tolerance. Where f stays inside the band over
//     a whole interval (multiple roots, clusters, near-tangencies) double precision
//     cannot tell where its sign changes, and that interval is marked noisy.
//  2. Each noisy interval is clipped again with double-double arithmetic, whose noise
//     band is 2^-52 times smaller: it separates roots 1e-8 apart and resolves a double
//     root into the one or two real roots the given coefficients really have. If even
//     that finds no sign change, f touches zero without crossing (within rounding of its
//     coefficients); we report the touching point, found as the root of f' there.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "bernstein.hpp"
#include "double_double.hpp"
#include "hull_clip.hpp"
#include "status.hpp"

namespace illustrator {

// A clip that keeps more than this fraction of its interval has stalled (several roots,
// or a multiple root converging linearly): split the interval in half instead. 0.8 is
// the seed's "less than 20% removed".
constexpr double kMinShrink = 0.8;

// The noise band is this many times the first-order rounding bound n u sum|c_k| of de
// Casteljau evaluation; the factor covers the two splits of a restriction and the error
// of the restricted coefficients themselves.
constexpr double kNoiseFactor = 8.0;

// Unit roundoff of double-double arithmetic (2^-104), used for the phase-2 band.
constexpr double kDoubleDoubleEpsilon = DBL_EPSILON * DBL_EPSILON;

// Pending intervals of one clipping run. Depth-first search pushes two halves per split
// and pops one, so the depth is bounded by the number of nested splits, which the
// tolerance limits to about log2(1/tol) per root cluster.
constexpr int kStackCapacity = 256;

// Default cap on clipping steps per call; a degree-n polynomial needs a handful per root.
constexpr int kDefaultMaxIterations = 5000;

// An interval this many ulps wide counts as converged whatever the tolerance: outward
// rounding keeps each clipped interval at least two ulps wide.
constexpr double kMinUlps = 4.0;

// The spacing of doubles at |x|.
inline double ulp_at(double x) {
  const double m = std::fabs(x);
  return std::nextafter(m, HUGE_VAL) - m;
}

struct RootRegion {
  double a, b;    // in [0, 1]
  double fa, fb;  // f(a), f(b): the end coefficients of the restriction
  bool noisy;     // f lies within its rounding band on all of [a, b]
};

// The root inside a converged region: where the chord through (a, f(a)) and (b, f(b))
// crosses zero. On an interval below the tolerance f is a line to within its curvature
// times width^2, so this is one more order of accuracy than the midpoint for free; exact
// zeros at the ends (roots at 0 or 1, or on a split point) are returned exactly.
inline bool changes_sign(const RootRegion& r) {
  return r.fa == 0.0 || r.fb == 0.0 || (r.fa < 0.0) != (r.fb < 0.0);
}

inline double root_in_region(const RootRegion& r) {
  if (r.fa == 0.0) return r.a;
  if (r.fb == 0.0) return r.b;
  if (changes_sign(r)) {
    const double t = r.a + (r.b - r.a) * (r.fa / (r.fa - r.fb));
    return std::clamp(t, r.a, r.b);
  }
  return 0.5 * (r.a + r.b);
}

struct RootsResult {
  Status status = Status::ok;
  int count = 0;
  int iterations = 0;
};

namespace detail {

// Clip f (coefficients in arithmetic Real, on [0, 1]) inside [a0, b0] against the band
// |f| <= band. Emits, left to right, intervals that may hold a root: converged ones
// (width <= tol) and noisy ones. emit returns false to stop early (smallest root).
template <class Real, class Emit>
Status clip_root_regions(const Real* c, int n, double a0, double b0, double band, double tol,
                         int max_iterations, int& iterations, Emit&& emit) {
  struct Span { double a, b; };
  Span stack[kStackCapacity];
  int top = 0;
  stack[top++] = {a0, b0};
  Real w[kMaxDegree + 1];
  double d[kMaxDegree + 1];
  while (top > 0) {
    auto [a, b] = stack[--top];
    while (true) {
      if (++iterations > max_iterations) return Status::iteration_cap;
      bernstein_restrict(c, n, Real(a), Real(b), w);
      bool above = true, below = true, inside = true;
      for (int k = 0; k <= n; ++k) {
        d[k] = double(w[k]);
        above = above && d[k] > band;
        below = below && d[k] < -band;
        inside = inside && std::fabs(d[k]) <= band;
      }
      if (above || below) break;  // the hull misses the band: no root here
      if (inside) {
        if (!emit(RootRegion{a, b, d[0], d[n], true})) return Status::ok;
        break;
      }
      // Converged below the tolerance, or below what doubles can split: an interval a
      // few ulps wide cannot shrink further, and a tol under that must not loop.
      if (b - a <= std::max(tol, kMinUlps * ulp_at(b))) {
        if (!emit(RootRegion{a, b, d[0], d[n], false})) return Status::ok;
        break;
      }
      const ParameterRange r = clip_to_hull(d, n, -band, band);
      if (r.empty()) break;
      // The clip's slack is relative to b - a; near quadratic convergence one step can
      // shrink the interval below one ulp of t, where rounding a + (b - a) r to nearest
      // could step past the root and lose it (seen in double-double, whose band is far
      // below the value of f one ulp from a root). Round the new ends outward.
      const double na = std::max(a, std::nextafter(a + (b - a) * r.lo, -HUGE_VAL));
      const double nb = std::min(b, std::nextafter(a + (b - a) * r.hi, HUGE_VAL));
      if (nb - na > kMinShrink * (b - a)) {
        if (top + 2 > kStackCapacity) return Status::iteration_cap;
        const double m = 0.5 * (na + nb);
        stack[top++] = {m, nb};  // right half waits; the left is searched first
        stack[top++] = {na, m};
        break;
      }
      a = na;
      b = nb;
    }
  }
  return Status::ok;
}

// Merges overlapping or adjacent (within tol) regions as they arrive in increasing
// order and hands each finished region to `finish`, which returns false to stop.
template <class Finish>
struct RegionMerger {
  double tol;
  Finish finish;
  bool has = false;
  RootRegion pending{};

  bool add(const RootRegion& r) {
    if (has && r.a <= pending.b + tol) {
      if (r.b >= pending.b) {
        pending.b = r.b;
        pending.fb = r.fb;
      }
      pending.noisy = pending.noisy || r.noisy;
      return true;
    }
    bool go_on = true;
    if (has) go_on = finish(pending);
    pending = r;
    has = true;
    return go_on;
  }
  bool flush() {
    if (!has) return true;
    has = false;
    return finish(pending);
  }
};

template <class Finish>
RegionMerger<Finish> make_merger(double tol, Finish f) {
  return RegionMerger<Finish>{tol, f};
}

inline double max_abs(const double* c, int n) {
  double m = 0.0;
  for (int k = 0; k <= n; ++k) m = std::max(m, std::fabs(c[k]));
  return m;
}

}  // namespace detail

// Steps at most on a bracketed simple root (sign_decided_roots): from the chord's root
// Newton converges quadratically; the bracket keeps each step inside.
constexpr int kBracketedNewtonSteps = 60;

// The roots bernstein_roots would find where the signs of the coefficients decide them,
// without clipping: returns how many (written to out, ascending), or -1 where they do
// not (call bernstein_roots then). The coefficients are exact, and so are their signs
// and f(0) = c0, f(1) = cn; the roots in (0, 1) are at most the sign changes of the
// coefficients, and as many modulo 2 (variation diminishing). bernstein_roots also
// reports a touch, where f comes within its rounding band of zero without crossing:
// none can happen where |f| stays above the band, which every rule below makes sure of.
//  - An end coefficient exactly zero: a root at that end, exactly (as bernstein_roots
//    returns it), and the roots of the quotient by t (or 1 - t), decided in turn (an
//    axis-aligned edge meeting another at a shared vertex).
//  - Every coefficient outside the band: no sign change, no root (|f| >= min |c_k|);
//    one, exactly one root, found by Newton inside the bracket [0, 1].
//  - One end coefficient inside the band, the others outside it and of one sign (a curve
//    ending at the point, within rounding): f(end) is in the band, so the rule needs f'
//    there large enough that f' keeps its sign while f crosses the band (|f'(end)|^2 >
//    2 band max|f''|). Then f leaves the band monotonically: a root (by Newton in [0, 1])
//    where f(end) and the next coefficient differ in sign, none where they agree.
//  - A Newton root is returned where its position is decided within tol by the rounding
//    of f (band / |f'| <= tol), else -1 (a multiple root: clipping's double-double phase
//    resolves it). So is anything else (more sign changes, both ends in the band).
// point_on_curve asks here first. Most end-point tests of a drawing's curve pairs end
// here (an end point lying on a line, or on an arc where its coordinate is monotone):
// their clipping, with its double-double phase for roots at the ends, was half of the
// pairs' time (a NIST part's front view: 2.8 us a pair before, 1.7 after, one thread).
inline int sign_decided_roots(const double* c, int n, double tol, double* out, int& iterations) {
  if (n < 1 || n > kMaxDegree) return -1;
  if (c[0] == 0.0 || c[n] == 0.0) {
    // t B^(n-1)_k = (k + 1) / n B^n_(k+1) and (1 - t) B^(n-1)_k = (n - k) / n B^n_k.
    const bool low = c[0] == 0.0;
    double g[kMaxDegree];
    for (int k = 0; k < n; ++k) g[k] = low ? n * c[k + 1] / (k + 1) : n * c[k] / (n - k);
    if (detail::max_abs(g, n - 1) == 0.0) return -1;  // the zero polynomial
    double rest[kMaxDegree];
    const int found = n == 1 ? 0 : sign_decided_roots(g, n - 1, tol, rest, iterations);
    if (found < 0) return -1;
    // A root of the quotient within tol of the end is the end's own root again (a
    // double root there, split by rounding): bernstein_roots merges such a cluster and
    // keeps the exact end.
    const double end = low ? 0.0 : 1.0;
    int count = 0;
    if (low) out[count++] = end;
    for (int k = 0; k < found; ++k)
      if (std::fabs(rest[k] - end) > tol) out[count++] = rest[k];
    if (!low) out[count++] = end;
    return count;
  }
  const double scale = detail::max_abs(c, n), band = kNoiseFactor * n * DBL_EPSILON * scale;
  const bool low_in = !(std::fabs(c[0]) > band), high_in = !(std::fabs(c[n]) > band);
  for (int k = 1; k < n; ++k)
    if (!(std::fabs(c[k]) > band)) return -1;
  int changes = 0;
  for (int k = 1; k <= n; ++k) changes += (c[k] > 0.0) != (c[k - 1] > 0.0);
  if (low_in || high_in) {
    if (low_in && high_in) return -1;
    const int end = low_in ? 0 : n, next = low_in ? 1 : n - 1;
    // The others of one sign: any change is the end's own.
    if (changes != ((c[end] > 0.0) != (c[next] > 0.0) ? 1 : 0)) return -1;
    // |f''| <= 2 n (n - 1) max |c_k| on [0, 1].
    const double slope = n * (c[next] - c[end]);
    if (!(slope * slope > 2.0 * band * 2.0 * n * (n - 1) * scale)) return -1;
    if (changes == 0) return 0;
  } else if (changes == 0) {
    return 0;
  }
  if (changes > 1) return -1;
  ++iterations;
  if (n == 1) {
    out[0] = std::clamp(c[0] / (c[0] - c[1]), 0.0, 1.0);
    return 1;
  }
  double d[kMaxDegree];
  bernstein_derivative(c, n, d);
  // Newton inside the bracket [a, b] (f(a) and f(b) of opposite signs); where a step
  // would leave it, the bracket's chord (false position, with the Illinois halving of
  // the end that stays, so that a convex f does not pin one end), to full precision.
  double a = 0.0, fa = c[0], b = 1.0, fb = c[n];
  double t = fa / (fa - fb);
  int kept = 0;  // the end that stayed on the last false-position step: -1 a, +1 b
  for (int step = 0; step < kBracketedNewtonSteps && b - a > kMinUlps * ulp_at(t); ++step) {
    ++iterations;
    const double f = bernstein_eval(c, n, t);
    if (f == 0.0) break;
    if ((f > 0.0) == (fb > 0.0)) {
      b = t;
      fb = f;
      if (kept == -1) fa *= 0.5;
      kept = -1;
    } else {
      a = t;
      fa = f;
      if (kept == 1) fb *= 0.5;
      kept = 1;
    }
    double next = t - f / bernstein_eval(d, n - 1, t);
    if (next > a && next < b) kept = 0;
    else next = (a * fb - b * fa) / (fb - fa);
    if (!(next > a && next < b)) next = 0.5 * (a + b);
    const bool converged = std::fabs(next - t) <= kMinUlps * ulp_at(t);
    t = next;
    if (converged) break;
  }
  if (!(band <= tol * std::fabs(bernstein_eval(d, n - 1, t)))) return -1;
  out[0] = t;
  return 1;
}

// Roots of f(t) = sum c_k B_k^n(t) in [0, 1], ascending, written to out (capacity n).
// tol: width in t below which a clipped interval counts as one root.
// smallest: stop after the smallest root.
// brackets (optional, capacity 2n): for root k, the converged region [a, b] it came
// from (a == b for the touching point of a root that does not cross), for a caller who
// refines a root found at a coarse tolerance.
inline RootsResult bernstein_roots(const double* c, int n, double tol, bool smallest,
                                   int max_iterations, double* out, double* brackets = nullptr) {
  RootsResult res;
  if (n > kMaxDegree) {
    res.status = Status::degree_too_high;
    return res;
  }
  for (int k = 0; k <= n; ++k) {
    if (!std::isfinite(c[k])) {
      res.status = Status::invalid_input;
      return res;
    }
  }
  const double scale = detail::max_abs(c, n);
  if (scale == 0.0) {
    res.status = Status::zero_polynomial;
    return res;
  }
  if (n == 0) return res;  // a non-zero constant

  auto put = [&](double t, double a, double b) {
    if (res.count >= n) return;
    if (brackets) {
      brackets[2 * res.count] = a;
      brackets[2 * res.count + 1] = b;
    }
    out[res.count++] = t;
  };

  // Phase 2 on one noisy region: double-double clipping of f, else f' for a touch.
  DoubleDouble cdd[kMaxDegree + 1];
  for (int k = 0; k <= n; ++k) cdd[k] = c[k];
  auto resolve_noisy = [&](const RootRegion& region) -> Status {
    const int before = res.count;
    const double band = kNoiseFactor * n * kDoubleDoubleEpsilon * scale;
    auto merger = detail::make_merger(tol, [&](const RootRegion& r) {
      put(root_in_region(r), r.a, r.b);
      return !smallest;
    });
    Status st = detail::clip_root_regions(cdd, n, region.a, region.b, band, tol, max_iterations,
                                          res.iterations,
                                          [&](const RootRegion& r) { return merger.add(r); });
    if (st != Status::ok) return st;
    merger.flush();
    if (res.count > before) return Status::ok;
    // No sign change even at 106 bits. If f' vanishes in the region, f touches zero
    // there (within the rounding of its coefficients): report the extremum of smallest
    // |f| (there may be a flat pair). If f' does not vanish, f is monotone and merely
    // small, as next to a root just outside [0, 1]: nothing to report.
    bool touches = false;
    double best_t = 0.0;
    double best_f = HUGE_VAL;
    if (n >= 2) {
      DoubleDouble ddd[kMaxDegree + 1];
      bernstein_derivative(cdd, n, ddd);
      double dscale = 0.0;
      for (int k = 0; k < n; ++k) dscale = std::max(dscale, std::fabs(ddd[k].hi));
      const double dband = kNoiseFactor * (n - 1) * kDoubleDoubleEpsilon * dscale;
      st = detail::clip_root_regions(ddd, n - 1, region.a, region.b, dband, tol, max_iterations,
                                     res.iterations, [&](const RootRegion& r) {
                                       const double t = root_in_region(r);
                                       const double f = std::fabs(
                                           double(bernstein_eval(cdd, n, DoubleDouble(t))));
                                       if (f < best_f) {
                                         touches = true;
                                         best_f = f;
                                         best_t = t;
                                       }
                                       return true;
                                     });
      if (st != Status::ok) return st;
    }
    if (touches) put(best_t, best_t, best_t);
    return Status::ok;
  };

  Status status = Status::ok;
  auto merger = detail::make_merger(tol, [&](const RootRegion& r) {
    // Double precision has not proved a root unless f changes sign across the region.
    // A noisy region, or a converged one whose ends agree in sign (f dips into its
    // noise band), goes to double-double even when narrower than tol: it may hold two
    // roots, a touch, or none at all, as next to a root just outside [0, 1].
    if (r.noisy || !changes_sign(r)) {
      status = worse(status, resolve_noisy(r));
    } else {
      put(root_in_region(r), r.a, r.b);
    }
    return status == Status::ok && !(smallest && res.count > 0);
  });
  const double band = kNoiseFactor * n * DBL_EPSILON * scale;
  Status st = detail::clip_root_regions(c, n, 0.0, 1.0, band, tol, max_iterations, res.iterations,
                                        [&](const RootRegion& r) { return merger.add(r); });
  if (status == Status::ok && !(smallest && res.count > 0)) merger.flush();
  res.status = worse(st, status);
  if (smallest && res.count > 1) res.count = 1;
  // Ascending (insertion sort: at most n roots, already nearly in order), each root
  // keeping its bracket.
  for (int k = 1; k < res.count; ++k)
    for (int j = k; j > 0 && out[j] < out[j - 1]; --j) {
      std::swap(out[j], out[j - 1]);
      if (brackets) {
        std::swap(brackets[2 * j], brackets[2 * j - 2]);
        std::swap(brackets[2 * j + 1], brackets[2 * j - 1]);
      }
    }
  return res;
}

}  // namespace illustrator
