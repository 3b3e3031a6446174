// Faces whose surface is a plane, a circular cylinder, a circular cone or a sphere (the
// ray meets the whole surface where a polynomial of degree at most 2 in t vanishes) or a
// torus (degree 4): the hit's face parameters follow from its point in closed form.
// Their patches are exact rational conversions of the same surface
// (importers/occ_surfaces.py), so the closed form stands in for clipping those patches:
// same roots, no iterations. (The torus is no quadric; it is here as the one more
// surface of revolution CAD fillets are made of, solved the same way.)
//
// Parametrisations (OpenCASCADE's, in the frame O, X, Y, Z of the surface's gp_Ax3; Y is
// taken as given, so a left-handed frame is fine):
//   plane     P = O + u X + v Y
//   cylinder  P = O + R (cos u X + sin u Y) + v Z
//   cone      P = O + (R + v sin a) (cos u X + sin u Y) + v cos a Z
//   sphere    P = O + R cos v (cos u X + sin u Y) + R sin v Z
//   torus     P = O + (R + r cos v) (cos u X + sin u Y) + r sin v Z
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "patch.hpp"
#include "roots.hpp"

namespace illustrator {

// A line passing the cone's apex closer than this fraction of the apex's distance from
// the ray's origin goes through it: the rounding of the quadratic's coefficients near
// its double root there is a few ulps of that distance.
constexpr double kApexReach = 1e-12;

// A ray passing a cylinder or sphere (or a cone, by its discriminant) this close to
// tangent, relative to the sizes the quadratic's terms are made of, touches it: the
// tangent point is its one root. Its terms carry a few ulps of rounding, so a ray that
// is tangent by construction (an edge lying in a face tangent to a fillet) comes out a
// hair inside or outside; clipping the patches answers such a ray with its tangent
// point too (its noise floor, kRayNoiseFactor, is about this size).
constexpr double kTangentReach = 64 * DBL_EPSILON;

// Roots of a ray with the torus's quartic, in the ray's distance from its point nearest
// the centre, are sought to this fraction of the torus's size; Newton then polishes
// each (kTorusNewtonSteps) to rounding.
constexpr double kTorusRootTol = 1e-10;
constexpr int kTorusNewtonSteps = 3;
// The roots are sought this fraction of the torus's size beyond its bounding sphere.
constexpr double kTorusReach = 1e-6;

// The most points a ray meets one of these surfaces in (the torus's quartic).
constexpr int kMaxSurfaceRoots = 4;

enum class QuadricKind : int { none = 0, plane = 1, cylinder = 2, cone = 3, sphere = 4, torus = 5 };

struct Quadric {
  QuadricKind kind = QuadricKind::none;
  Vec3 origin, x, y, z;
  double radius = 0.0, semi_angle = 0.0;
  double minor_radius = 0.0;  // the torus's tube
  // Of the cone's semi-angle, computed once by derive() (per ray they were a tan, a cos
  // and a sin): its tan, cos and sin, and the apex O - (R / tan a) Z.
  double tan_a = 0.0, cos_a = 1.0, sin_a = 0.0;
  Vec3 apex;

  // Set the derived members from the frame, radius and semi-angle (after setting them).
  void derive() {
    tan_a = std::tan(semi_angle);
    cos_a = std::cos(semi_angle);
    sin_a = std::sin(semi_angle);
    apex = kind == QuadricKind::cone ? origin - (radius / tan_a) * z : origin;
  }
};

namespace detail {

// Roots of a t^2 + 2 b t + c = 0 (note the 2 b), ascending; the stable form that never
// subtracts nearly equal terms (q = -(b + sign(b) sqrt(b^2 - a c))). A double root of
// a tangent ray is returned once: it is one point of the surface.
inline int half_b_quadratic(double a, double b, double c, double t[2]) {
  if (a == 0.0) {
    if (b == 0.0) return 0;
    t[0] = -c / (2.0 * b);
    return 1;
  }
  double disc = b * b - a * c;
  if (disc < 0.0 && -disc <= kTangentReach * (b * b + std::fabs(a * c))) disc = 0.0;
  if (disc < 0.0) return 0;
  if (disc == 0.0) {
    t[0] = -b / a;
    return 1;
  }
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  const double r0 = q / a, r1 = q != 0.0 ? c / q : -r0;
  t[0] = std::min(r0, r1);
  t[1] = std::max(r0, r1);
  return 2;
}

// Bernstein coefficients on s in [0, 1] of a polynomial of degree n <= 4 given by its
// power coefficients e_j in y = 2 s - 1 (expanding (2 s - 1)^j into g_i s^i, then
// b_k = sum_{j <= k} C(k, j) / C(n, j) g_j). The table stands for `binomial`, whose
// divisions a ray meeting a torus would pay each time.
inline void bernstein_of_centred(const double* e, int n, double* b) {
  static constexpr double kBinomial[5][5] = {
      {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};
  double g[5] = {0, 0, 0, 0, 0};
  for (int j = 0; j <= n; ++j) {
    double two = 1.0;
    for (int i = 0; i <= j; ++i, two *= 2.0) g[i] += e[j] * kBinomial[j][i] * two * ((j - i) % 2 ? -1.0 : 1.0);
  }
  for (int k = 0; k <= n; ++k) {
    b[k] = 0.0;
    for (int j = 0; j <= k; ++j) b[k] += kBinomial[k][j] / kBinomial[n][j] * g[j];
  }
}

}  // namespace detail

// The real roots in [m - h, m + h] of the depressed quartic f = x^4 + p x^2 + q x + c,
// ascending (at most 4, written to x): Bernstein roots on the interval (roots.hpp), each
// polished by Newton on the quartic; and touches: a ray tangent to the torus has a
// double root there, which rounding can lift off zero (a wall's line running up a
// cylinder into the fillet that continues it). A critical point of f (a root of f')
// where f is zero to within kTangentReach (as for the quadrics) of `magnitude`, the size
// of the terms f's coefficients were computed from, is that touch; `touch` flags the
// roots that are touches, found either way (their place is known only to about
// sqrt(eps)).
inline int depressed_quartic_roots(double p, double q, double c, double m, double h, double magnitude, double* x,
                                   bool* touch, int& iterations) {
  // f and f' at x = m + h y, in powers of y.
  const double m2 = m * m, h2 = h * h;
  const double e[5] = {(m2 + p) * m2 + q * m + c, (4 * m2 * m + 2 * p * m + q) * h, (6 * m2 + p) * h2,
                       4 * m * h2 * h, h2 * h2};
  double b[5], db[4];
  detail::bernstein_of_centred(e, 4, b);
  // f lies above its smallest Bernstein coefficient: where that is above the touch
  // reach, the ray passes the torus by.
  if (*std::min_element(b, b + 5) > kTangentReach * magnitude) return 0;
  // f's critical points are those of its Bernstein form in s (x = m + h (2 s - 1)).
  bernstein_derivative(b, 4, db);
  double s[4], crit[3];
  const RootsResult r = bernstein_roots(b, 4, kTorusRootTol, false, kDefaultMaxIterations, s);
  iterations += r.iterations;
  if (r.status != Status::ok) return 0;
  const RootsResult rc = bernstein_roots(db, 3, kTorusRootTol, false, kDefaultMaxIterations, crit);
  iterations += rc.iterations;
  int count = 0;
  for (int i = 0; i < r.count; ++i) {
    double t = m + h * (2 * s[i] - 1);
    for (int step = 0; step < kTorusNewtonSteps; ++step) {
      const double t2 = t * t, f = (t2 + p) * t2 + q * t + c, df = (4 * t2 + 2 * p) * t + q;
      if (df == 0.0) break;
      const double next = t - f / df;
      // A step out of the root's bracket is the double root of a touch, where Newton
      // crawls: the bracket's point stands.
      if (!(std::fabs(next - t) <= 2 * kTorusRootTol * h)) break;
      t = next;
    }
    touch[count] = false;
    x[count++] = t;
  }
  for (int i = 0; rc.status == Status::ok && i < rc.count; ++i) {
    const double t = m + h * (2 * crit[i] - 1), t2 = t * t;
    if (!(std::fabs((t2 + p) * t2 + q * t + c) <= kTangentReach * magnitude)) continue;
    // A touch the root solve found already is that root.
    bool found = false;
    for (int k = 0; k < count; ++k)
      if (std::fabs(x[k] - t) <= std::sqrt(kTangentReach) * h) found = touch[k] = true;
    if (!found && count < kMaxSurfaceRoots) {
      touch[count] = true;
      x[count++] = t;
    }
  }
  // Ascending (insertion sort of at most four, flags alongside).
  for (int i = 1; i < count; ++i)
    for (int k = i; k > 0 && x[k - 1] > x[k]; --k) {
      std::swap(x[k - 1], x[k]);
      std::swap(touch[k - 1], touch[k]);
    }
  return count;
}

// Parameters t of the points where o + t d meets the whole surface, ascending (at most
// kMaxSurfaceRoots; a ray lying in the surface, or parallel to a plane, meets it nowhere
// here); `touch` flags the torus's touches, placed only to about sqrt(eps).
// The cylinder and sphere are solved about the ray's point nearest the axis / centre:
// there the quadratic is b = 0 and the roots are t_c -/+ sqrt(.), free of the
// cancellation a far origin would bring (a ray starts a diagonal away from the model).
inline int ray_quadric(const Quadric& q, const Vec3& o, const Vec3& d, double t[kMaxSurfaceRoots], bool touch[kMaxSurfaceRoots],
                       int& iterations) {
  for (int i = 0; i < kMaxSurfaceRoots; ++i) touch[i] = false;
  const Vec3 w = o - q.origin;
  switch (q.kind) {
    case QuadricKind::plane: {
      const double dn = dot(d, q.z);
      if (dn == 0.0) return 0;
      t[0] = -dot(w, q.z) / dn;
      return std::isfinite(t[0]) ? 1 : 0;
    }
    case QuadricKind::cylinder: {
      // Across the axis: a = (w.X, w.Y), da = (d.X, d.Y).
      const double ax = dot(w, q.x), ay = dot(w, q.y), dx = dot(d, q.x), dy = dot(d, q.y);
      const double dd = dx * dx + dy * dy;
      if (dd == 0.0) return 0;
      const double inv_dd = 1.0 / dd;  // one division for two (see the sphere's)
      const double tc = -(ax * dx + ay * dy) * inv_dd;
      const double cx = ax + tc * dx, cy = ay + tc * dy;
      const double r = std::sqrt(cx * cx + cy * cy);
      if (q.radius - r < -kTangentReach * std::max(q.radius, std::sqrt(ax * ax + ay * ay))) return 0;
      const double s = std::sqrt(std::max(0.0, (q.radius - r) * (q.radius + r)) * inv_dd);
      t[0] = tc - s;
      t[1] = tc + s;
      return s > 0.0 ? 2 : 1;
    }
    case QuadricKind::sphere: {
      // One division by d.d for the two: 1 / d.d is found while w.d is, and the root's
      // path (a division, a square root, a division, a square root) loses a division.
      const double dd = dot(d, d), inv_dd = 1.0 / dd;
      const double tc = -dot(w, d) * inv_dd;
      const double r = length(w + tc * d);
      if (q.radius - r < -kTangentReach * std::max(q.radius, length(w))) return 0;
      const double s = std::sqrt(std::max(0.0, (q.radius - r) * (q.radius + r)) * inv_dd);
      t[0] = tc - s;
      t[1] = tc + s;
      return s > 0.0 ? 2 : 1;
    }
    case QuadricKind::cone: {
      // About the apex A = O - (R / tan a) Z the radius R + tan(a) z is tan(a) times the
      // height above it: x^2 + y^2 = (tan(a) h)^2, both nappes (the parametrisation's
      // radius R + v sin a takes either sign; the face's v range picks its nappe). The
      // quadratic is solved about the ray's point nearest the apex, the cone's one
      // singular point: far from it the roots are well apart, near it the terms are
      // small. (Not about the point nearest the axis, as for the cylinder: a ray along
      // the axis meets the cone, and that point runs off to infinity.)
      const double k = q.tan_a;
      const Vec3 wa = o - q.apex;
      const double dd = dot(d, d), t_apex = -dot(wa, d) / dd;
      const Vec3 near = wa + t_apex * d;
      const double cx = dot(near, q.x), cy = dot(near, q.y), cz = k * dot(near, q.z);
      const double dx = dot(d, q.x), dy = dot(d, q.y), dz = k * dot(d, q.z);
      double roots[2];
      const int n = detail::half_b_quadratic(dx * dx + dy * dy - dz * dz, cx * dx + cy * dy - cz * dz,
                                             cx * cx + cy * cy - cz * cz, roots);
      // A line through the apex meets the cone there in a double root, which rounding
      // turns into a pair or into none: the apex itself stands for it.
      const double reach = kApexReach * length(wa);
      const bool through_apex = length(near) <= reach;
      int count = 0;
      if (through_apex) t[count++] = t_apex;
      for (int i = 0; i < n && count < 2; ++i) {
        const double r = t_apex + roots[i];
        if (!(through_apex && std::fabs(roots[i]) * std::sqrt(dd) <= 2.0 * reach)) t[count++] = r;
      }
      if (count == 2 && t[0] > t[1]) std::swap(t[0], t[1]);
      return count;
    }
    case QuadricKind::torus: {
      // About the ray's point p nearest the centre, along the unit direction e, a point
      // p + x e has |P|^2 = |p|^2 + x^2, and the torus (|P|^2 + R^2 - r^2)^2 = 4 R^2 (P_x^2
      // + P_y^2) reads x^4 + (2 A - 4 R^2 e_xy^2) x^2 - 8 R^2 (p_xy . e_xy) x + A^2 -
      // 4 R^2 |p_xy|^2 = 0 with A = |p|^2 + R^2 - r^2: no cubic term, and no cancellation
      // from a far origin. The torus lies within R + r of the centre, hence the roots
      // within L = sqrt((R + r)^2 - |p|^2) of p.
      const double len = length(d);
      const Vec3 e = (1.0 / len) * d;
      const double tc = -dot(w, e);
      const Vec3 near = w + tc * e;
      // The root interval reaches a little beyond L: a root at the outer equator lies at
      // its very end, where the sign of the quartic there is rounding.
      const double R = q.radius, r = q.minor_radius, outer = (std::fabs(R) + r) * (1.0 + kTorusReach);
      const double pp = dot(near, near);
      if (pp > outer * outer) return 0;
      const double L = std::sqrt(outer * outer - pp) + kTorusReach * outer;
      const double px = dot(near, q.x), py = dot(near, q.y), ex = dot(e, q.x), ey = dot(e, q.y);
      // The torus also lies within r of its equatorial plane: a ray across the plane
      // (seen along the axis) is in that slab only on a short stretch, where the
      // quartic's roots are sought (a tighter interval, fewer subdivisions).
      double lo = -L, hi = L;
      const double pz = dot(near, q.z), ez = dot(e, q.z), slab = r * (1.0 + kTorusReach) + kTorusReach * outer;
      if (ez != 0.0) {
        const double a = (-slab - pz) / ez, b = (slab - pz) / ez;
        lo = std::max(lo, std::min(a, b));
        hi = std::min(hi, std::max(a, b));
      } else if (std::fabs(pz) > slab) {
        return 0;
      }
      if (!(lo <= hi)) return 0;
      const double A = pp + R * R - r * r, R4 = 4 * R * R;
      // The quartic's constant term is the difference of two terms of size (R + r)^4 on a
      // ray that touches the torus, its leading term L^4 at the interval's ends.
      const double magnitude = A * A + R4 * (px * px + py * py) + L * L * L * L;
      double x[kMaxSurfaceRoots];
      const int n = depressed_quartic_roots(2 * A - R4 * (ex * ex + ey * ey), -2 * R4 * (px * ex + py * ey),
                                            A * A - R4 * (px * px + py * py), 0.5 * (lo + hi), 0.5 * (hi - lo),
                                            magnitude, x, touch, iterations);
      for (int i = 0; i < n; ++i) t[i] = (tc + x[i]) / len;
      return n;
    }
    case QuadricKind::none: break;
  }
  return 0;
}

// One face parameter of a surface point, in the form that places it in a patch without
// trigonometry: a length (`angle` false: the plane's coordinates, the cylinder's and
// cone's v), or an angle given by a vector (c, s) = r (cos, sin) of it, with its length r
// (found with the vector, where that is shorter: a sphere's latitude vector (rho, z) has
// r = |p - O| from the point at once, not after rho's square root). No default values: a
// ray's table of roots (RayScene::QuadricRoots) holds eight of them, filled only where it
// has roots, and clearing them held 8% of the traversal's profile samples on a sphere.
// Braces give every member a value, zero where omitted.
struct SurfaceCoordinate {
  bool angle;
  double value, c, s, r;
};

// Is the surface's u (along_u) or v parameter an angle (quadric_coordinates gives it as
// a vector)? u on the surfaces of revolution, v on the sphere and the torus.
inline bool angle_parameter(const Quadric& q, bool along_u) {
  switch (q.kind) {
    case QuadricKind::cylinder:
    case QuadricKind::cone: return along_u;
    case QuadricKind::sphere:
    case QuadricKind::torus: return true;
    default: return false;
  }
}

// A piece's interval of one face parameter, widened by `reach` (owner units) at both
// ends, as a test on a SurfaceCoordinate: a cheap bound, before a root is placed in the
// piece's own parameter (ParameterMap::to_piece_of_angle, a division each), on which
// pieces it may lie. An angle is tested by its vector (c, s) against
// the arc's end directions, without trigonometry; an arc of half a turn or more (no
// piece of a closed-form face spans that much: their maps are half-angle maps of at
// most a quarter turn) holds every angle, and leaves the test to the placing.
struct ParameterWindow {
  bool angle = false, every_angle = false;
  double lo = 0.0, hi = 0.0;  // a value's bounds
  double c0 = 1.0, s0 = 0.0;  // an angle's arc runs counterclockwise from (c0, s0)
  double c1 = 1.0, s1 = 0.0;  // to (c1, s1)

  ParameterWindow() = default;
  ParameterWindow(bool is_angle, double a, double b, double reach) : angle(is_angle) {
    lo = std::min(a, b) - reach;
    hi = std::max(a, b) + reach;
    if (!angle) return;
    every_angle = hi - lo >= M_PI;
    c0 = std::cos(lo), s0 = std::sin(lo), c1 = std::cos(hi), s1 = std::sin(hi);
  }

  // The same window (the rest follows from these).
  bool same(const ParameterWindow& w) const { return angle == w.angle && lo == w.lo && hi == w.hi; }

  bool holds(const SurfaceCoordinate& x) const {
    if (!angle) return x.value >= lo && x.value <= hi;
    // Counterclockwise of the start and clockwise of the end. A zero vector (a pole,
    // which every piece holds) passes both.
    return every_angle || (c0 * x.s - s0 * x.c >= 0.0 && x.c * s1 - x.s * c1 >= 0.0);
  }
};

// Face parameters (u, v) of the surface point p.
inline void quadric_coordinates(const Quadric& q, const Vec3& p, SurfaceCoordinate& u, SurfaceCoordinate& v) {
  const Vec3 w = p - q.origin;
  const double a = dot(w, q.x), b = dot(w, q.y), c = dot(w, q.z);
  switch (q.kind) {
    case QuadricKind::plane:
      u = {false, a, 0.0, 0.0, 0.0};
      v = {false, b, 0.0, 0.0, 0.0};
      return;
    case QuadricKind::cylinder:
      u = {true, 0.0, a, b, std::sqrt(a * a + b * b)};
      v = {false, c, 0.0, 0.0, 0.0};
      return;
    case QuadricKind::cone: {
      const double along = c / q.cos_a;
      // On the nappe where R + v sin a < 0 the point lies opposite its angle.
      const double sign = q.radius + along * q.sin_a < 0.0 ? -1.0 : 1.0;
      u = {true, 0.0, sign * a, sign * b, std::sqrt(a * a + b * b)};
      v = {false, along, 0.0, 0.0, 0.0};
      return;
    }
    case QuadricKind::sphere: {
      // sqrt, not hypot: model coordinates are far from overflow, and hypot guards slowly.
      const double rho = std::sqrt(a * a + b * b);
      u = {true, 0.0, a, b, rho};
      v = {true, 0.0, rho, c, std::sqrt(a * a + b * b + c * c)};
      return;
    }
    case QuadricKind::torus: {
      u = {true, 0.0, a, b, std::sqrt(a * a + b * b)};
      // The tube's angle, about its centre line at distance R from the axis.
      const double across = u.r - q.radius;
      v = {true, 0.0, across, c, std::sqrt(across * across + c * c)};
      return;
    }
    case QuadricKind::none: break;
  }
  u = v = {false, NAN, 0.0, 0.0, 0.0};
}

// A vector along the surface's normal at its point p, of a sign that stays the same
// over any patch of it away from where it vanishes (the cone's apex, the torus's axis;
// zero there): the direction of P_u x P_v up to a positive factor and a sign fixed by
// the frame's handedness and, on a cone, by its nappe. From the parametrisations above:
//   plane     X x Y
//   cylinder  the radial part of p - O
//   sphere    p - O
//   cone      cos a r - sin a Z, r the unit radial vector of the angle u
//   torus     p - (O + R r), the tube's centre line at the point's angle
// A ray's hit takes its normal from here instead of from its patch's partials (a
// rational patch jet), where its patch agrees (RayScene::quadric_sign).
inline Vec3 quadric_normal_direction(const Quadric& q, const Vec3& p) {
  if (q.kind == QuadricKind::plane) return cross(q.x, q.y);
  const Vec3 w = p - q.origin;
  if (q.kind == QuadricKind::sphere) return w;
  const double a = dot(w, q.x), b = dot(w, q.y), c = dot(w, q.z);
  const Vec3 radial = a * q.x + b * q.y;
  const double rho = std::sqrt(a * a + b * b);
  switch (q.kind) {
    case QuadricKind::cylinder: return radial;
    case QuadricKind::cone: {
      if (!(rho > 0.0)) return {0.0, 0.0, 0.0};
      // The angle u names the radial direction on the nappe where R + v sin a > 0 and
      // the opposite one beyond the apex (quadric_coordinates).
      const double along = c / q.cos_a;
      const double sign = q.radius + along * q.sin_a < 0.0 ? -1.0 : 1.0;
      return (sign * q.cos_a / rho) * radial - q.sin_a * q.z;
    }
    case QuadricKind::torus:
      if (!(rho > 0.0)) return {0.0, 0.0, 0.0};
      return (1.0 - q.radius / rho) * radial + c * q.z;
    default: break;  // none; the plane and sphere returned above
  }
  return {0.0, 0.0, 0.0};
}

// The surface point at face parameters (u, v).
inline Vec3 quadric_point(const Quadric& q, double u, double v) {
  switch (q.kind) {
    case QuadricKind::plane: return q.origin + u * q.x + v * q.y;
    case QuadricKind::cylinder:
      return q.origin + (q.radius * std::cos(u)) * q.x + (q.radius * std::sin(u)) * q.y + v * q.z;
    case QuadricKind::cone: {
      const double r = q.radius + v * std::sin(q.semi_angle);
      return q.origin + (r * std::cos(u)) * q.x + (r * std::sin(u)) * q.y + (v * std::cos(q.semi_angle)) * q.z;
    }
    case QuadricKind::sphere: {
      const double r = q.radius * std::cos(v);
      return q.origin + (r * std::cos(u)) * q.x + (r * std::sin(u)) * q.y + (q.radius * std::sin(v)) * q.z;
    }
    case QuadricKind::torus: {
      const double r = q.radius + q.minor_radius * std::cos(v);
      return q.origin + (r * std::cos(u)) * q.x + (r * std::sin(u)) * q.y + (q.minor_radius * std::sin(v)) * q.z;
    }
    case QuadricKind::none: break;
  }
  return {NAN, NAN, NAN};
}

}  // namespace illustrator
