// Is a point of a drawing line hidden: does the ray from it toward the eye meet a face
// that is not the line's own surface grazed at the start? (illustrator/hlr.py,
// hidden_at, holds the reasons; Python passes the distances.) One call per point, all
// of the ray walk in the kernel: a first query takes any hit; only where that one was a
// graze are the nearest hits walked, graze by graze. Points are asked in runs along
// their lines: the sub-patch that hid one point is tried first for the next (`hint`).
#pragma once

#include <algorithm>
#include <cmath>

#include "bernstein.hpp"
#include "ray_scene.hpp"

namespace illustrator {

struct GrazeRule {
  double start;       // rays begin this far from their point (past the line's own faces)
  double reach;       // a hit nearer than this can be a graze
  double gap;         // an edge's face entered this close behind the start is the edge itself
  int retries;        // grazes stepped past after the first nearest query
};

// The faces a line's point lies on: `own` (a silhouette's face; a hit on it close by is
// a graze), `leaving` (an edge's faces, -1 for none; a hit on one close by whose outward
// normal faces the eye is the ray leaving the solid it started just inside; a hit on one
// whose tangent plane passes close to the start is the ray starting just outside it,
// or running along it).
struct LineFaces {
  int own, leaving0, leaving1;
};

inline bool is_graze(const RayScene& scene, const RayHit& h, Vec3 toward_eye, const LineFaces& f,
                     const GrazeRule& rule) {
  if (h.face < 0) return false;  // the metaballs: no line's own surface
  if (h.face == f.own) return h.t < rule.reach;
  if (h.face != f.leaving0 && h.face != f.leaving1) return false;
  const double facing = dot(h.normal, toward_eye);
  if (facing > 0.0 && h.t < rule.reach) return true;
  // Only an edge between two faces bounds a solid the ray can have started just outside
  // of, or run along (a free boundary's ray entering its sheet crosses it). The normal is
  // a unit vector: t |facing| is the start's distance from the face's tangent plane at
  // the hit. Close by, within the gap or the face's own tolerance (the source places the
  // face and its edges no closer than that), the ray entered the face it started just
  // outside of. At any distance, within the face's tolerance, the ray runs along the
  // face (seen edge-on, the ray in it: the intersector meets it anywhere, tangent). In
  // neither case does the face lie in front of the edge; farther from the plane, the
  // face curves over the edge (or the ray skims through the solid) and hides it.
  if (f.leaving0 < 0 || f.leaving1 < 0) return false;
  const double plane = h.t * std::fabs(facing), tolerance = scene.face_tolerance(h.face);
  return plane <= (h.t < rule.reach ? std::max(rule.gap, tolerance) : tolerance);
}

// `hint`: the sub-patch that hid the previous point of the run (-1 for none), set to
// the one that hides this point. It is searched first, for hits beyond the graze
// reach only: there no hit is the ray's crossing at its start or a graze of the line's
// own face, so one that is no graze of an edge's face either hides the point, as it
// does when the any-hit query below finds it. Nearer hits (a ray running along a
// tangle of tangent faces) are left to that query and the walk.
inline bool hidden_toward_eye(const RayScene& scene, Vec3 point, Vec3 toward_eye, const LineFaces& faces,
                              const GrazeRule& rule, int& hint) {
  const double far = std::numeric_limits<double>::infinity();
  if (hint >= 0) {
    const RayHit h = scene.any_hit_on(hint, point, toward_eye, rule.reach, far);
    if (std::isfinite(h.t) && !is_graze(scene, h, toward_eye, faces, rule)) return true;
  }
  // The own face's hits nearer than the reach are grazes: the any-hit query does not
  // seek them. The walk below does: a tolerant hit on a neighbouring face there is the
  // same crossing as one of them (RayScene::intersect pairs the two), not a face in
  // front.
  const StartFaces starts{{faces.own, faces.leaving0, faces.leaving1}, rule.reach};
  const StartFaces walk_starts{{faces.own, faces.leaving0, faces.leaving1}};
  RayHit h = scene.intersect(point, toward_eye, rule.start, far, true, starts);
  if (!std::isfinite(h.t)) return false;
  // A tolerant hit close by may be the crossing the ray made at its start, found again
  // on a neighbouring face within their tolerances: only the nearest query, which pairs
  // such hits (RayScene::intersect), can tell; the any-hit query does not pair them.
  const bool start_crossing = h.tolerant && h.t < rule.reach;
  if (!start_crossing && !is_graze(scene, h, toward_eye, faces, rule)) {
    hint = h.sub;
    return true;
  }
  double start = rule.start;
  for (int attempt = 0; attempt <= rule.retries; ++attempt) {
    h = scene.intersect(point, toward_eye, start, far, false, walk_starts);
    if (!std::isfinite(h.t)) return false;
    if (!is_graze(scene, h, toward_eye, faces, rule)) {
      hint = h.sub;
      return true;
    }
    start = h.t + rule.start;
  }
  return false;
}

// The model point at s of a 3D rational segment of k homogeneous control points
// (w x, w y, w z, w), by de Casteljau on each coordinate (as bernstein.evaluate).
inline Vec3 segment_point(const double* net, int k, double s) {
  double c[4][kMaxDegree + 1];
  for (int j = 0; j < k; ++j)
    for (int q = 0; q < 4; ++q) c[q][j] = net[4 * j + q];
  const int n = k - 1;
  const double w = bernstein_eval(c[3], n, s);
  return {bernstein_eval(c[0], n, s) / w, bernstein_eval(c[1], n, s) / w, bernstein_eval(c[2], n, s) / w};
}

// `steps` bisections of [lo, hi] on a segment whose visibility differs at its ends
// (hidden_lo at lo): the midpoint replaces the end of its own visibility.
inline void bisect_change(const RayScene& scene, const double* net, int k, Vec3 toward_eye,
                          const LineFaces& faces, const GrazeRule& rule, bool hidden_lo, int steps,
                          double& lo, double& hi) {
  int hint = -1;
  for (int step = 0; step < steps; ++step) {
    const double m = 0.5 * (lo + hi);
    if (hidden_toward_eye(scene, segment_point(net, k, m), toward_eye, faces, rule, hint) == hidden_lo)
      lo = m;
    else
      hi = m;
  }
}

}  // namespace illustrator
