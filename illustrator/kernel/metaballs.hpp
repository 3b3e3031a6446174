// Ray / metaball iso-surface intersection by Bezier clipping (seed section 5.2;
// DESIGN.md "Metaballs"). Ball i adds q_i C(r^2 / R_i^2) with Wyvill's degree-6 field
// C(x) = (1 - x)^2 (1 - 4x/9) for x <= 1, 0 beyond; the surface is sum = T.
//
// Along the chord where the ray crosses ball i, with s in [0, 1] and a = 1 - p^2/R^2
// (p the ray's distance from the centre), x = 1 - 4 a s (1 - s), so the ball's field is
// a degree-6 Bernstein function with coefficients (0, 0, 16a^2/27, (8/45)(5 + 8a)a^2,
// 16a^2/27, 0, 0) times q_i. The chord ends cut the ray into sections on which the same
// balls are active (and so do the chords' middles, where each ball's field peaks: on a
// section every ball's own field is then monotone, and a section rarely holds more than
// one root); on each, every active ball's function is restricted to the section
// (de Casteljau), the coefficients added and T subtracted, and the smallest root found
// by Bezier clipping (roots.hpp). The first section with a root holds the hit. The field
// is continuous across chord ends (C and C' vanish at x = 1), so a root is a crossing
// in either direction: a ray starting inside the surface finds where it leaves.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

#include "bernstein.hpp"
#include "bvh.hpp"
#include "hull_clip.hpp"
#include "patch.hpp"
#include "roots.hpp"

namespace illustrator {

// The face code of a metaball hit (faces are numbered from 0; a miss is -1).
constexpr int kMetaballFace = -2;

// Degree of one ball's field along a ray.
constexpr int kBallDegree = 6;

// Bezier clipping stops when a section's root is bracketed to this fraction of the
// section; Newton steps on the section's polynomial, kept inside the bracket (which holds
// a sign change), finish the root to rounding. A clipping pass costs about three Newton
// steps; measured on the primary rays of samples/teapot_cup.toml (CPU time per ball hit,
// one core), 1e-2 and 3e-2 are fastest, 1e-1 and 3e-1 4% slower; clipping passes per
// hit: 2.9 at 1e-2, 2.4 at 1e-1, 1.9 at 3e-1. We take 1e-1: the seed measures its method
// by clipping passes per hit (about 2.0, issue #6 asks <= 2.5), and the 4% it costs is
// below this machine's run-to-run noise; the bench reports time per hit beside the count.
constexpr double kBallClipTol = 1e-1;

// Polishing a clipped root: at most this many Newton-or-bisection steps (bisection alone
// takes a 1e-2 region below 1e-15 in 50), and the step (in the section's parameter)
// below which it has converged: after 1e-13 the next Newton step is far below rounding.
constexpr int kBallNewtonSteps = 64;
constexpr double kBallNewtonTol = 1e-13;

// Nested splits of a section at its control polygon's peak before clipping (each split
// parts one pair of roots; two levels cover the walls a few balls make in one section).
constexpr int kMaxPolygonSplits = 2;

// Clips of a single-root section before the general root finder takes over: clipping
// a simple root converges quadratically, so a handful reach kBallClipTol; a very flat
// function that shrinks slowly is left to roots.hpp, which splits.
constexpr int kMaxSingleRootClips = 8;

// Chords of one ray handled at once. A ray crossing more balls is walked in windows:
// the chords with the smallest entry parameters are kept, and the window ends where
// the first dropped chord starts (where the kept balls alone are the field).
constexpr int kMaxChordsPerWindow = 128;

// Two roots of intersect_all this close (relative to the ray's scale) are one root
// found on both sides of a section boundary.
constexpr double kDuplicateBallHit = 1e-12;

struct Ball {
  Vec3 center;
  double radius = 0.0;
  double density = 0.0;
};

struct MetaballHit {
  double t = std::numeric_limits<double>::infinity();
  Vec3 normal{};
  // Bezier clipping passes on the sections handed to the root finder (as roots.hpp
  // counts them), plus one per split of a section at its control polygon's peak.
  int iterations = 0;
};

// Wyvill's field and its slope in x = r^2 / R^2, for x <= 1.
inline double wyvill_field(double x) { return (1.0 - x) * (1.0 - x) * (1.0 - 4.0 * x / 9.0); }
inline double wyvill_slope(double x) { return -(1.0 - x) * (22.0 - 12.0 * x) / 9.0; }

namespace detail {

// One ball's stretch of the ray: t in [enter, leave], its field there in Bernstein form
// on that chord, and a = 1 - p^2/R^2 and the density, for values at single points.
struct BallChord {
  double enter, leave;
  double c[kBallDegree + 1];
  double a, density;
  int ball;

  double middle() const { return 0.5 * (enter + leave); }
  // The field at ray parameter t on the chord: q w^2 (5 + 4w) / 9, w = 4 a s (1 - s).
  double value(double t) const {
    const double s = std::clamp((t - enter) / (leave - enter), 0.0, 1.0);
    const double w = 4.0 * a * s * (1.0 - s);
    return density * w * w * (5.0 + 4.0 * w) / 9.0;
  }
};

}  // namespace detail

class MetaballField {
 public:
  MetaballField() = default;
  MetaballField(std::vector<Ball> balls, double threshold)
      : balls_(std::move(balls)), threshold_(threshold) {
    std::vector<Box3> boxes(balls_.size());
    for (std::size_t i = 0; i < balls_.size(); ++i) {
      const Ball& b = balls_[i];
      const double lo[3] = {b.center.x - b.radius, b.center.y - b.radius, b.center.z - b.radius};
      const double hi[3] = {b.center.x + b.radius, b.center.y + b.radius, b.center.z + b.radius};
      boxes[i].grow(lo);
      boxes[i].grow(hi);
    }
    bvh_ = BVH(boxes);
    max_overlap_ = overlap_bound();
  }

  bool empty() const { return balls_.empty(); }
  int ball_count() const { return int(balls_.size()); }
  double threshold() const { return threshold_; }

  // A bound on the number of balls containing any one point: 1 + the most balls one
  // ball's sphere meets. A ray's walk keeps at most kMaxChordsPerWindow chords at once.
  int max_overlap() const { return max_overlap_; }

  // The first crossing of the iso-surface along o + t d with t_min < t < t_max.
  MetaballHit intersect(Vec3 o, Vec3 d, double t_min, double t_max) const {
    MetaballHit hit;
    walk(o, d, t_min, t_max, false, hit.iterations,
         [&](double t, const detail::BallChord* chords, int count) {
           hit.t = t;
           hit.normal = normal_at(o + t * d, d, chords, count);
           return false;
         });
    return hit;
  }

  // Every crossing with t_min < t < t_max, ascending, appended to out; returns the
  // clipping steps taken.
  int intersect_all(Vec3 o, Vec3 d, double t_min, double t_max,
                    std::vector<MetaballHit>& out) const {
    int iterations = 0;
    const std::size_t first = out.size();
    const double scale = length(o) + length(d) * (std::isfinite(t_max) ? std::fabs(t_max) : 0.0);
    walk(o, d, t_min, t_max, true, iterations,
         [&](double t, const detail::BallChord* chords, int count) {
           const bool repeat = out.size() > first && std::fabs(t - out.back().t) <=
                                                         kDuplicateBallHit * (scale + std::fabs(t));
           if (!repeat) {
             MetaballHit h;
             h.t = t;
             h.normal = normal_at(o + t * d, d, chords, count);
             out.push_back(h);
           }
           return true;
         });
    return iterations;
  }

  // The field sum_i q_i C_i at a point (for checks; queries use the chords).
  double field(Vec3 p) const {
    double f = 0.0;
    for (const Ball& b : balls_) {
      const Vec3 m = p - b.center;
      const double x = dot(m, m) / (b.radius * b.radius);
      if (x < 1.0) f += b.density * wyvill_field(x);
    }
    return f;
  }

 private:
  // Sweep along x over the spheres' extents: each ball meets the balls whose spheres
  // are no farther than the sum of the radii.
  int overlap_bound() const {
    const int n = int(balls_.size());
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    auto left = [&](int i) { return balls_[i].center.x - balls_[i].radius; };
    std::sort(order.begin(), order.end(), [&](int i, int j) { return left(i) < left(j); });
    std::vector<int> met(n, 0);
    for (int a = 0; a < n; ++a) {
      const Ball& p = balls_[order[a]];
      for (int b = a + 1; b < n && left(order[b]) <= p.center.x + p.radius; ++b) {
        const Ball& q = balls_[order[b]];
        const double reach = p.radius + q.radius;
        const Vec3 gap = p.center - q.center;
        if (dot(gap, gap) <= reach * reach) {
          ++met[order[a]];
          ++met[order[b]];
        }
      }
    }
    return n == 0 ? 0 : 1 + *std::max_element(met.begin(), met.end());
  }

  // The chord of ball `index` on the ray, false if the ray passes outside it.
  bool chord(int index, Vec3 o, Vec3 d, double dd, detail::BallChord& out) const {
    const Ball& b = balls_[index];
    const Vec3 m = o - b.center;
    const double tc = -dot(m, d) / dd;  // closest approach
    const Vec3 closest = m + tc * d;    // from the centre: p^2 without cancellation
    const double r2 = b.radius * b.radius;
    const double h2 = r2 - dot(closest, closest);
    if (!(h2 > 0.0)) return false;  // a ray touching the sphere meets a field of 0
    const double half = std::sqrt(h2 / dd);
    const double a = h2 / r2;
    const double q = b.density;
    out.enter = tc - half;
    out.leave = tc + half;
    out.c[0] = out.c[1] = out.c[5] = out.c[6] = 0.0;
    out.c[2] = out.c[4] = q * (16.0 / 27.0) * a * a;
    out.c[3] = q * (8.0 / 45.0) * (5.0 + 8.0 * a) * a * a;
    out.a = a;
    out.density = q;
    out.ball = index;
    return true;
  }

  // Chords of the balls whose spheres the ray crosses within [lo, hi], at most
  // kMaxChordsPerWindow of them: those entering first (a max-heap on entry while
  // collecting). Returns where the window of exact field ends (hi if none was dropped).
  double collect(Vec3 o, Vec3 d, double lo, double hi, detail::BallChord* chords,
                 int& count) const {
    count = 0;
    double window_end = hi;
    const double od[3] = {o.x, o.y, o.z};
    const double inv[3] = {slab_inverse(d.x), slab_inverse(d.y), slab_inverse(d.z)};
    const double dd = dot(d, d);
    auto later = [](const detail::BallChord& x, const detail::BallChord& y) {
      return x.enter < y.enter;
    };
    bvh_visit(bvh_, od, inv, lo, hi, [&](int index) {
      detail::BallChord c;
      if (!chord(index, o, d, dd, c) || c.leave <= lo || c.enter >= hi) return;
      if (count < kMaxChordsPerWindow) {
        chords[count++] = c;
        std::push_heap(chords, chords + count, later);
      } else if (c.enter < chords[0].enter) {
        window_end = std::min(window_end, chords[0].enter);
        std::pop_heap(chords, chords + count, later);
        chords[count - 1] = c;
        std::push_heap(chords, chords + count, later);
      } else {
        window_end = std::min(window_end, c.enter);
      }
    });
    return window_end;
  }

  // Roots of g (a section's field minus T, in the section's parameter u), polished, in
  // ascending order, that `accept` takes (the ray's range); found(u) returns false to
  // stop. With `all` false only the smallest accepted root is wanted.
  //
  // The number of sign changes of the coefficients bounds the number of roots. A section
  // whose coefficients change sign more than once (a ray through a wall between the
  // outside and a hollow, within one section) is first split where its control polygon
  // peaks, which usually parts the roots: clipping then converges on one simple root
  // at once instead of stalling on two and splitting at the middle.
  template <class Accept, class Found>
  static bool section_roots(const double* g, double u0, double u1, int depth, bool all,
                            int& iterations, Accept&& accept, Found&& found) {
    int extreme = 0, changes = 0;
    double peak = 0.0;
    for (int k = 1; k <= kBallDegree; ++k) {
      if ((g[k] < 0.0) != (g[k - 1] < 0.0)) ++changes;
      if ((g[k] < 0.0) != (g[0] < 0.0) && std::fabs(g[k]) > peak) {
        peak = std::fabs(g[k]);
        extreme = k;
      }
    }
    if (changes == 0) return true;  // the hull misses zero
    if (changes > 1 && depth < kMaxPolygonSplits && extreme > 0 && extreme < kBallDegree) {
      ++iterations;  // a subdivision step, as a stalled clip's split
      double left[kBallDegree + 1], right[kBallDegree + 1];
      const double v = double(extreme) / kBallDegree, um = u0 + (u1 - u0) * v;
      bernstein_split(g, kBallDegree, v, left, right);
      return section_roots(left, u0, um, depth + 1, all, iterations, accept, found) &&
             section_roots(right, um, u1, depth + 1, all, iterations, accept, found);
    }
    auto at = [&](double v) { return u0 + (u1 - u0) * v; };
    double one;
    if (changes == 1 && single_root(g, iterations, one)) {
      const double u = at(one);
      return !accept(u) || found(u);
    }
    double roots[kBallDegree], brackets[2 * kBallDegree];
    RootsResult r =
        bernstein_roots(g, kBallDegree, kBallClipTol, !all, kDefaultMaxIterations, roots, brackets);
    iterations += r.iterations;
    auto polished = [&](int k) {
      return at(polish(g, roots[k], brackets[2 * k], brackets[2 * k + 1]));
    };
    if (!all && r.count > 0 && !accept(polished(0))) {
      // The smallest root lies on the range's start (a ray starting on the surface, or
      // rounding of the start): the hit is a later root of the section.
      r = bernstein_roots(g, kBallDegree, kBallClipTol, false, kDefaultMaxIterations, roots,
                          brackets);
      iterations += r.iterations;
    }
    for (int k = 0; k < r.count; ++k) {
      const double u = polished(k);
      if (accept(u) && !found(u)) return false;
    }
    return true;
  }

  // The root of a g whose coefficients change sign once: it has exactly one (Descartes'
  // rule of signs holds in the Bernstein basis), simple, so clipping needs no splits, no
  // double-double phase and no last pass to prove the root: clip until the bracket is
  // below kBallClipTol, then polish inside it. False if rounding empties the hull (then
  // the general root finder decides).
  static bool single_root(const double* g, int& iterations, double& root) {
    double scale = 0.0;
    for (int k = 0; k <= kBallDegree; ++k) scale = std::max(scale, std::fabs(g[k]));
    const double band = kNoiseFactor * kBallDegree * DBL_EPSILON * scale;
    double w[kBallDegree + 1];
    std::copy(g, g + kBallDegree + 1, w);
    double a = 0.0, b = 1.0;
    for (int step = 0; step < kMaxSingleRootClips; ++step) {
      ++iterations;
      const ParameterRange r = clip_to_hull(w, kBallDegree, -band, band);
      if (r.empty()) return false;
      // Outward rounding, as in roots.hpp: the root must stay inside.
      const double na = std::max(a, std::nextafter(a + (b - a) * r.lo, -HUGE_VAL));
      const double nb = std::min(b, std::nextafter(a + (b - a) * r.hi, HUGE_VAL));
      a = na;
      b = nb;
      if (b - a <= kBallClipTol) {
        root = polish(g, 0.5 * (a + b), a, b);
        return true;
      }
      bernstein_restrict(g, kBallDegree, a, b, w);
    }
    return false;
  }

  // Newton on g from a clipped root u, kept inside the converged region [lo, hi] that
  // clipping isolated it in (a sign change, and no other crossing). Where g does not
  // change sign across the region (a ray touching the surface), u stands.
  static double polish(const double* g, double u, double lo, double hi) {
    const double glo = bernstein_eval(g, kBallDegree, lo), ghi = bernstein_eval(g, kBallDegree, hi);
    if (glo == 0.0) return lo;
    if (ghi == 0.0) return hi;
    if ((glo < 0.0) == (ghi < 0.0)) return u;
    // Newton where it converges fast, bisection where it does not (near a double root,
    // Newton only halves the error): the bracket shrinks at least by half every other
    // step (rtsafe, Numerical Recipes 9.4).
    const bool rising = glo < 0.0;
    double dg[kBallDegree];
    bernstein_derivative(g, kBallDegree, dg);
    double x = u, last_step = hi - lo;
    for (int step = 0; step < kBallNewtonSteps; ++step) {
      const double f = bernstein_eval(g, kBallDegree, x);
      if (f == 0.0) return x;
      if ((f < 0.0) == rising) lo = std::max(lo, x);
      else hi = std::min(hi, x);
      const double slope = bernstein_eval(dg, kBallDegree - 1, x);
      double next = slope != 0.0 ? x - f / slope : lo;
      if (!(next > lo && next < hi) || std::fabs(next - x) > 0.5 * last_step)
        next = 0.5 * (lo + hi);
      last_step = std::fabs(next - x);
      x = next;
      if (last_step <= kBallNewtonTol || hi - lo <= kBallNewtonTol) break;
    }
    return x;
  }

  // Visit the iso-surface crossings with t_min < t < t_max in increasing t (only the
  // first unless `all`): visit(t, chords, count) gets the window's chords (for the
  // normal) and returns true to go on.
  template <class Visit>
  void walk(Vec3 o, Vec3 d, double t_min, double t_max, bool all, int& iterations,
            Visit&& visit) const {
    if (balls_.empty() || !(t_min < t_max)) return;
    detail::BallChord chords[kMaxChordsPerWindow];
    double ends[3 * kMaxChordsPerWindow + 2];
    double lo = t_min;
    while (lo < t_max) {
      int count = 0;
      const double hi = collect(o, d, lo, t_max, chords, count);
      // hi > lo while no point lies in more than kMaxChordsPerWindow balls (the
      // builder checks: max_overlap); the test keeps the walk finite regardless.
      if (count == 0 || !(hi > lo)) return;
      int n_ends = 0;
      ends[n_ends++] = lo;
      ends[n_ends++] = hi;
      for (int k = 0; k < count; ++k) {
        const double cut[3] = {chords[k].enter, chords[k].middle(), chords[k].leave};
        for (double c : cut)
          if (c > lo && c < hi) ends[n_ends++] = c;
      }
      std::sort(ends, ends + n_ends);
      for (int e = 0; e + 1 < n_ends; ++e) {
        const double s0 = ends[e], s1 = ends[e + 1];
        if (!(s0 < s1) || !std::isfinite(s0) || !std::isfinite(s1)) continue;
        double g[kBallDegree + 1];
        if (!section_function(chords, count, s0, s1, g)) continue;
        auto t_of = [&](double u) { return s0 + (s1 - s0) * u; };
        const bool go_on = section_roots(
            g, 0.0, 1.0, 0, all, iterations,
            [&](double u) {
              const double t = t_of(u);
              return t > t_min && t < t_max;
            },
            [&](double u) { return visit(t_of(u), chords, count); });
        if (!go_on) return;
      }
      if (!(hi < t_max)) return;
      lo = hi;
    }
  }

  // g = (sum of the active balls' fields) - T on [s0, s1], in Bernstein form; false if
  // the section cannot hold a root. Sections end at the chords' middles too, so each
  // ball's field is monotone on a section, between its values at the ends: their sums
  // bound the field, and a section wholly above or below T is passed over before any
  // restriction (most sections of a ray are).
  bool section_function(const detail::BallChord* chords, int count, double s0, double s1,
                        double* g) const {
    double least = 0.0, most = 0.0, size = threshold_;
    bool any = false;
    const double mid = 0.5 * (s0 + s1);
    for (int i = 0; i < count; ++i) {
      const detail::BallChord& c = chords[i];
      if (!(c.enter < mid && mid < c.leave)) continue;
      const double f0 = c.value(s0), f1 = c.value(s1);
      least += std::min(f0, f1);
      most += std::max(f0, f1);
      size += std::fabs(c.density);
      any = true;
    }
    const double noise = kNoiseFactor * DBL_EPSILON * size;
    if (!any || most < threshold_ - noise || least > threshold_ + noise) return false;
    for (int k = 0; k <= kBallDegree; ++k) g[k] = -threshold_;
    for (int i = 0; i < count; ++i) {
      const detail::BallChord& c = chords[i];
      if (!(c.enter < mid && mid < c.leave)) continue;
      const double len = c.leave - c.enter;
      const double u0 = std::clamp((s0 - c.enter) / len, 0.0, 1.0);
      const double u1 = std::clamp((s1 - c.enter) / len, 0.0, 1.0);
      double w[kBallDegree + 1];
      if (u0 < u1) {
        bernstein_restrict(c.c, kBallDegree, u0, u1, w);
      } else {
        // A section below the chord's parameter resolution: the field is one value there.
        const double f = bernstein_eval(c.c, kBallDegree, u0);
        for (int k = 0; k <= kBallDegree; ++k) w[k] = f;
      }
      for (int k = 0; k <= kBallDegree; ++k) g[k] += w[k];
    }
    bool above = true, below = true;
    for (int k = 0; k <= kBallDegree; ++k) {
      above = above && g[k] > 0.0;
      below = below && g[k] < 0.0;
    }
    return !(above || below);
  }

  // Outward unit normal at a surface point: -grad(field) / |grad|, the field falling
  // outward. Only balls whose chord the point lies on contribute.
  Vec3 normal_at(Vec3 p, Vec3 d, const detail::BallChord* chords, int count) const {
    Vec3 grad{};
    for (int i = 0; i < count; ++i) {
      const Ball& b = balls_[chords[i].ball];
      const Vec3 m = p - b.center;
      const double r2 = b.radius * b.radius;
      const double x = dot(m, m) / r2;
      if (x < 1.0) grad = grad + (b.density * wyvill_slope(x) * 2.0 / r2) * m;
    }
    const double len = length(grad);
    // A vanishing gradient (a saddle of the field on the surface) has no normal: face the ray.
    if (!(len > 0.0) || !std::isfinite(len)) return (-1.0 / length(d)) * d;
    return (-1.0 / len) * grad;
  }

  std::vector<Ball> balls_;
  double threshold_ = 0.0;
  int max_overlap_ = 0;
  BVH bvh_;
};

}  // namespace illustrator
