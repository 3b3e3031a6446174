// Faces whose surface is a plane, a circular cylinder, a circular cone or a sphere:
// the ray meets the whole surface where a polynomial of degree at most 2 in t vanishes,
// and the hit's face parameters follow from its point in closed form. Their patches are
// exact rational conversions of the same surface (importers/occ_surfaces.py), so the
// closed form stands in for clipping those patches: same roots, no iterations.
//
// Parametrisations (OpenCASCADE's, in the frame O, X, Y, Z of the surface's gp_Ax3; Y is
// taken as given, so a left-handed frame is fine):
//   plane     P = O + u X + v Y
//   cylinder  P = O + R (cos u X + sin u Y) + v Z
//   cone      P = O + (R + v sin a) (cos u X + sin u Y) + v cos a Z
//   sphere    P = O + R cos v (cos u X + sin u Y) + R sin v Z
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "patch.hpp"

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

enum class QuadricKind : int { none = 0, plane = 1, cylinder = 2, cone = 3, sphere = 4 };

struct Quadric {
  QuadricKind kind = QuadricKind::none;
  Vec3 origin, x, y, z;
  double radius = 0.0, semi_angle = 0.0;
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

}  // namespace detail

// Parameters t of the points where o + t d meets the whole surface, ascending (at most
// 2; a ray lying in the surface, or parallel to a plane, meets it nowhere here).
// The cylinder and sphere are solved about the ray's point nearest the axis / centre:
// there the quadratic is b = 0 and the roots are t_c -/+ sqrt(.), free of the
// cancellation a far origin would bring (a ray starts a diagonal away from the model).
inline int ray_quadric(const Quadric& q, Vec3 o, Vec3 d, double t[2]) {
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
      const double tc = -(ax * dx + ay * dy) / dd;
      const double cx = ax + tc * dx, cy = ay + tc * dy;
      const double r = std::sqrt(cx * cx + cy * cy);
      if (q.radius - r < -kTangentReach * std::max(q.radius, std::sqrt(ax * ax + ay * ay))) return 0;
      const double s = std::sqrt(std::max(0.0, (q.radius - r) * (q.radius + r)) / dd);
      t[0] = tc - s;
      t[1] = tc + s;
      return s > 0.0 ? 2 : 1;
    }
    case QuadricKind::sphere: {
      const double dd = dot(d, d);
      const double tc = -dot(w, d) / dd;
      const double r = length(w + tc * d);
      if (q.radius - r < -kTangentReach * std::max(q.radius, length(w))) return 0;
      const double s = std::sqrt(std::max(0.0, (q.radius - r) * (q.radius + r)) / dd);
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
    case QuadricKind::none: break;
  }
  return 0;
}

// One face parameter of a surface point, in the form that places it in a patch without
// trigonometry: a length (`angle` false: the plane's coordinates, the cylinder's and
// cone's v), or an angle given by a vector (c, s) = r (cos, sin) of it.
struct SurfaceCoordinate {
  bool angle = false;
  double value = 0.0, c = 0.0, s = 0.0;
};

// Face parameters (u, v) of the surface point p.
inline void quadric_coordinates(const Quadric& q, Vec3 p, SurfaceCoordinate& u, SurfaceCoordinate& v) {
  const Vec3 w = p - q.origin;
  const double a = dot(w, q.x), b = dot(w, q.y), c = dot(w, q.z);
  switch (q.kind) {
    case QuadricKind::plane:
      u = {false, a};
      v = {false, b};
      return;
    case QuadricKind::cylinder:
      u = {true, 0.0, a, b};
      v = {false, c};
      return;
    case QuadricKind::cone: {
      const double along = c / q.cos_a;
      // On the nappe where R + v sin a < 0 the point lies opposite its angle.
      const double sign = q.radius + along * q.sin_a < 0.0 ? -1.0 : 1.0;
      u = {true, 0.0, sign * a, sign * b};
      v = {false, along};
      return;
    }
    case QuadricKind::sphere:
      u = {true, 0.0, a, b};
      // sqrt, not hypot: model coordinates are far from overflow, and hypot guards slowly.
      v = {true, 0.0, std::sqrt(a * a + b * b), c};
      return;
    case QuadricKind::none: break;
  }
  u = v = {false, NAN};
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
    case QuadricKind::none: break;
  }
  return {NAN, NAN, NAN};
}

}  // namespace illustrator
