// Ray / rational patch intersection by Bezier clipping (Nishita, Sederberg & Kakimoto
// 1990; DESIGN.md "Ray/patch"). The ray is the meet of two planes n1.X + c1 = 0 and
// n2.X + c2 = 0; each homogeneous control point gives D_ij = (n1.H + c1 w, n2.H + c2 w),
// a planar Bezier net whose zeros are the hits (weights are positive). Clipping in u
// uses the distance to a line through the origin parallel to the net's v-ward chord:
// that function changes little with v, so its hull, projected on u, brackets the root
// tightly; then v likewise; a step that removes less than 20% splits the region.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "hull_clip.hpp"
#include "patch.hpp"
#include "roots.hpp"

namespace illustrator {

// Region size (in the sub-patch's parameters) below which clipping hands over to Newton:
// from there Newton converges in two or three steps.
constexpr double kRayParamTol = 1e-7;

// Rounding noise of the plane distances, as a multiple of (m + n) eps times the
// coordinate scale: the net is restricted repeatedly, each split adding ~eps relative.
constexpr double kRayNoiseFactor = 16.0;

// Clipping steps on one sub-patch before giving up on it (a status, never a hang).
constexpr int kMaxRayPatchIterations = 200;

// Pending regions on one sub-patch (depth-first).
constexpr int kRayStackCapacity = 64;

// Newton steps polishing a hit, and the parameter step that counts as converged: after
// a step of 1e-10 the error is of order its square, far below rounding.
constexpr int kRayNewtonSteps = 8;
constexpr double kRayNewtonTol = 1e-10;

struct RayPlanes {
  Vec3 n1, n2;
  double c1, c2;
};

// Two planes through the ray o + t d with orthonormal normals, both perpendicular to d.
inline RayPlanes ray_planes(Vec3 o, Vec3 d) {
  const double len = length(d);
  const Vec3 u = (1.0 / len) * d;
  // The helper axis least aligned with d keeps n1 well conditioned.
  const double ax = std::fabs(u.x), ay = std::fabs(u.y), az = std::fabs(u.z);
  const Vec3 a = ax <= ay && ax <= az ? Vec3{1, 0, 0} : ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
  Vec3 n1 = cross(u, a);
  n1 = (1.0 / length(n1)) * n1;
  const Vec3 n2 = cross(u, n1);
  return {n1, n2, -dot(n1, o), -dot(n2, o)};
}

// A region of the sub-patch that clipping isolated (below kRayParamTol or stalled at
// noise level): its centre, where Newton starts. Or, `exact`, a root found in closed
// form (quadric.hpp) at ray parameter t: no Newton needed.
// No default member initializers: a traversal's array of candidates is left
// uninitialized (a 1 KB clear per ray otherwise); {u, v} value-initializes the rest
// (exact false).
struct RayCandidate {
  double u, v;
  bool exact;
  double t;
};

namespace detail {

// Range of u where the hull of the points (i/m, e_ij), all j, meets |e| <= eps: where
// the lower envelope reaches below eps and the upper one above -eps.
inline ParameterRange clip_net(const double* net2, int m, int n, bool along_u, double nx, double ny,
                               double eps) {
  const int a = along_u ? m : n, b = along_u ? n : m;
  double lo[kMaxPatchDegree + 1], hi[kMaxPatchDegree + 1];
  for (int i = 0; i <= a; ++i) {
    lo[i] = INFINITY;
    hi[i] = -INFINITY;
    for (int j = 0; j <= b; ++j) {
      const int k = along_u ? i * (n + 1) + j : j * (n + 1) + i;
      const double e = nx * net2[2 * k] + ny * net2[2 * k + 1];
      lo[i] = std::min(lo[i], e);
      hi[i] = std::max(hi[i], e);
    }
  }
  const ParameterRange below = clip_to_hull(lo, a, -INFINITY, eps);
  const ParameterRange above = clip_to_hull(hi, a, -eps, INFINITY);
  return {std::max(below.lo, above.lo), std::min(below.hi, above.hi)};
}

// The two lines to clip one direction against (unit normals; zero where a chord
// vanishes). The first, as Nishita's paper: perpendicular to the chord of the other
// direction, so that the distance changes little along it. Along a collapsed patch edge
// (a pole) that chord shrinks with the region, is lost in the noise of the distances or
// merely misleads, and the distance to its line can stay within the noise band while
// the net still spans many times that: nothing is ever clipped. The second line is
// perpendicular to the direction's own chord, which carries the net's variation there.
struct ClipLines {
  double nx = 0, ny = 0, ox = 0, oy = 0;
};

inline ClipLines clip_lines(const double* net2, int m, int n, bool along_u) {
  double cx = 0, cy = 0, ox = 0, oy = 0;
  if (along_u) {
    for (int i = 0; i <= m; ++i) {
      cx += net2[2 * (i * (n + 1) + n)] - net2[2 * (i * (n + 1))];
      cy += net2[2 * (i * (n + 1) + n) + 1] - net2[2 * (i * (n + 1)) + 1];
    }
    for (int j = 0; j <= n; ++j) {
      ox += net2[2 * (m * (n + 1) + j)] - net2[2 * j];
      oy += net2[2 * (m * (n + 1) + j) + 1] - net2[2 * j + 1];
    }
  } else {
    for (int j = 0; j <= n; ++j) {
      cx += net2[2 * (m * (n + 1) + j)] - net2[2 * j];
      cy += net2[2 * (m * (n + 1) + j) + 1] - net2[2 * j + 1];
    }
    for (int i = 0; i <= m; ++i) {
      ox += net2[2 * (i * (n + 1) + n)] - net2[2 * (i * (n + 1))];
      oy += net2[2 * (i * (n + 1) + n) + 1] - net2[2 * (i * (n + 1)) + 1];
    }
  }
  ClipLines lines;
  const double len = std::sqrt(cx * cx + cy * cy), own = std::sqrt(ox * ox + oy * oy);
  if (len > 0.0) {
    lines.nx = -cy / len;
    lines.ny = cx / len;
  }
  if (own > 0.0) {
    lines.ox = ox / own;
    lines.oy = oy / own;
  }
  return lines;
}

// Range of the direction that may hold roots: against the first line, and where that
// removes little, against the second as well (both ranges hold every root, and so does
// their intersection). The full range if both chords vanish.
inline ParameterRange clip_direction(const double* net2, int m, int n, bool along_u, double eps) {
  const ClipLines lines = clip_lines(net2, m, n, along_u);
  ParameterRange range{0.0, 1.0};
  if (lines.nx != 0.0 || lines.ny != 0.0) {
    range = clip_net(net2, m, n, along_u, lines.nx, lines.ny, eps);
    if (range.empty() || range.hi - range.lo <= kMinShrink) return range;
  }
  if (lines.ox != 0.0 || lines.oy != 0.0) {
    const ParameterRange own = clip_net(net2, m, n, along_u, lines.ox, lines.oy, eps);
    range = {std::max(range.lo, own.lo), std::min(range.hi, own.hi)};
  }
  return range;
}

}  // namespace detail

// Hits nearer than t_from along the ray o + t d are not wanted: regions of the patch
// lying wholly before it are dropped. The patch lies in the hull of its Cartesian control
// points (weights are positive), so a region whose points' ray parameters
// t_k = (P_k - o).d / d.d all fall below t_from holds no wanted hit. Carried as the
// homogeneous pair (T, W) = ((X - o W).d, W), restricted with the net.
struct RayFrom {
  Vec3 o, d;
  double t_from;
};

// Candidate hit regions of the ray (given by its planes) on a sub-patch's net (m x n,
// homogeneous). `scale` bounds the magnitude of the coordinates and ray origin, for the
// noise band. Returns the number of candidates written (at most `capacity`); adds the
// clipping steps to `iterations`. With `from`, regions wholly before from->t_from are
// dropped (a ray tangent to the sub-patch at its start: a silhouette point's, or an
// edge's leaving a fillet along the wall it joins; there clipping converges only
// linearly, on the double root, and the caller takes no hit that near).
inline int clip_ray_patch(const double* net, int m, int n, const RayPlanes& planes, double scale,
                          RayCandidate* out, int capacity, int& iterations, const RayFrom* from = nullptr) {
  double base[2 * kMaxNetPoints], work[2 * kMaxNetPoints];
  double base_t[2 * kMaxNetPoints], work_t[2 * kMaxNetPoints];
  const int points = (m + 1) * (n + 1);
  double wmax = 0.0;
  for (int k = 0; k < points; ++k) {
    const double* q = net + 4 * k;
    base[2 * k] = planes.n1.x * q[0] + planes.n1.y * q[1] + planes.n1.z * q[2] + planes.c1 * q[3];
    base[2 * k + 1] = planes.n2.x * q[0] + planes.n2.y * q[1] + planes.n2.z * q[2] + planes.c2 * q[3];
    wmax = std::max(wmax, q[3]);
  }
  double from_td = 0.0;  // t_from d.d, compared with T / W
  if (from) {
    const Vec3 d = from->d;
    const double od = dot(from->o, d);
    for (int k = 0; k < points; ++k) {
      const double* q = net + 4 * k;
      base_t[2 * k] = d.x * q[0] + d.y * q[1] + d.z * q[2] - od * q[3];
      base_t[2 * k + 1] = q[3];
    }
    // Rounding of T (of order eps |o| |d| W) must not drop a region the hit is in.
    from_td = from->t_from * dot(d, d) - kRayNoiseFactor * DBL_EPSILON * scale * length(d);
  }
  // Does the region (work_t holding its (T, W)) lie wholly before t_from?
  auto before_from = [&]() {
    for (int k = 0; k < points; ++k)
      if (work_t[2 * k] >= from_td * work_t[2 * k + 1]) return false;
    return true;
  };
  const double eps = kRayNoiseFactor * (m + n) * DBL_EPSILON * scale * wmax;
  struct Region { double u0, u1, v0, v1; };
  auto touches = [](const Region& a, const Region& b) {
    return a.u0 <= b.u1 + kRayParamTol && b.u0 <= a.u1 + kRayParamTol &&
           a.v0 <= b.v1 + kRayParamTol && b.v0 <= a.v1 + kRayParamTol;
  };
  Region last{};
  Region stack[kRayStackCapacity];
  int top = 0, found = 0, steps = 0;
  stack[top++] = {0.0, 1.0, 0.0, 1.0};
  while (top > 0 && found < capacity) {
    Region r = stack[--top];
    restrict_net(base, m, n, 2, r.u0, r.u1, r.v0, r.v1, work);
    if (from) restrict_net(base_t, m, n, 2, r.u0, r.u1, r.v0, r.v1, work_t);
    while (true) {
      if (from && before_from()) break;
      if (++steps > kMaxRayPatchIterations) {
        iterations += steps;
        return found;
      }
      // The origin of the distance plane must lie in the net's box.
      double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
      for (int k = 0; k < points; ++k) {
        x0 = std::min(x0, work[2 * k]);
        x1 = std::max(x1, work[2 * k]);
        y0 = std::min(y0, work[2 * k + 1]);
        y1 = std::max(y1, work[2 * k + 1]);
      }
      if (x0 > eps || x1 < -eps || y0 > eps || y1 < -eps) break;
      const double du = r.u1 - r.u0, dv = r.v1 - r.v0;
      const bool tiny = x1 - x0 <= 2 * eps && y1 - y0 <= 2 * eps;
      if ((du <= kRayParamTol && dv <= kRayParamTol) || tiny) {
        // Depth-first order emits the pieces of one root region one after another; at
        // a collapsed patch edge (a pole) the roots fill the whole edge, cut into strips
        // by the splits. Pieces touching the last one are that one root: extend it, so
        // the candidate slots stay free for the patch's other roots.
        if (found > 0 && touches(last, r)) {
          last = {std::min(last.u0, r.u0), std::max(last.u1, r.u1), std::min(last.v0, r.v0),
                  std::max(last.v1, r.v1)};
          out[found - 1] = {0.5 * (last.u0 + last.u1), 0.5 * (last.v0 + last.v1)};
        } else {
          last = r;
          out[found++] = {0.5 * (r.u0 + r.u1), 0.5 * (r.v0 + r.v1)};
        }
        break;
      }
      const ParameterRange ru = detail::clip_direction(work, m, n, true, eps);
      if (ru.empty()) break;
      restrict_net_in_place(work, m, n, 2, ru.lo, ru.hi, 0.0, 1.0);
      const ParameterRange rv = detail::clip_direction(work, m, n, false, eps);
      if (rv.empty()) break;
      restrict_net_in_place(work, m, n, 2, 0.0, 1.0, rv.lo, rv.hi);
      if (from) restrict_net_in_place(work_t, m, n, 2, ru.lo, ru.hi, rv.lo, rv.hi);
      const Region next{r.u0 + du * ru.lo, r.u0 + du * ru.hi, r.v0 + dv * rv.lo, r.v0 + dv * rv.hi};
      const bool stalled = ru.hi - ru.lo > kMinShrink && rv.hi - rv.lo > kMinShrink;
      if (stalled) {
        if (top + 2 > kRayStackCapacity) break;
        // Split the larger side in parameter; the other half waits on the stack.
        if (next.u1 - next.u0 >= next.v1 - next.v0) {
          const double mid = 0.5 * (next.u0 + next.u1);
          stack[top++] = {mid, next.u1, next.v0, next.v1};
          stack[top++] = {next.u0, mid, next.v0, next.v1};
        } else {
          const double mid = 0.5 * (next.v0 + next.v1);
          stack[top++] = {next.u0, next.u1, mid, next.v1};
          stack[top++] = {next.u0, next.u1, next.v0, mid};
        }
        break;
      }
      r = next;
    }
  }
  iterations += steps;
  return found;
}

}  // namespace illustrator
