// Is a point of a drawing line hidden: does the ray from it toward the eye meet a face
// that is not the line's own surface grazed at the start? (illustrator/hlr.py,
// hidden_at, holds the reasons; Python passes the distances.) One call per point, all
// of the ray walk in the kernel: a first query takes any hit; only where that one was a
// graze are the nearest hits walked, graze by graze.
#pragma once

#include <cmath>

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
// normal faces the eye is the ray leaving the solid it started just inside; one entered
// within `gap` of the start, measured from the face, is the ray starting just outside it).
struct LineFaces {
  int own, leaving0, leaving1;
};

inline bool is_graze(const RayHit& h, Vec3 toward_eye, const LineFaces& f, const GrazeRule& rule) {
  if (!(h.t < rule.reach)) return false;
  if (h.face == f.own) return true;
  if (h.face != f.leaving0 && h.face != f.leaving1) return false;
  const double facing = dot(h.normal, toward_eye);
  if (facing > 0.0) return true;
  // Entering: only an edge between two faces bounds a solid the ray can have started
  // just outside of (a free boundary's ray entering its sheet crosses it). The normal
  // is a unit vector: t |facing| is the start's distance from the face.
  return f.leaving0 >= 0 && f.leaving1 >= 0 && h.t * std::fabs(facing) <= rule.gap;
}

inline bool hidden_toward_eye(const RayScene& scene, Vec3 point, Vec3 toward_eye, const LineFaces& faces,
                              const GrazeRule& rule) {
  const double far = std::numeric_limits<double>::infinity();
  RayHit h = scene.intersect(point, toward_eye, rule.start, far, true);
  if (!std::isfinite(h.t)) return false;
  if (!is_graze(h, toward_eye, faces, rule)) return true;
  double start = rule.start;
  for (int attempt = 0; attempt <= rule.retries; ++attempt) {
    h = scene.intersect(point, toward_eye, start, far, false);
    if (!std::isfinite(h.t)) return false;
    if (!is_graze(h, toward_eye, faces, rule)) return true;
    start = h.t + rule.start;
  }
  return false;
}

}  // namespace illustrator
