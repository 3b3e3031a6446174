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
