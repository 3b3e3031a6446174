// A scene's patches prepared for ray queries: patches pre-split into flatter sub-patches
// (tighter boxes, faster clipping), a BVH over the sub-patches, and the faces' trim loops.
// Built once per scene; queries are const and run on all cores.
#pragma once

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "bvh.hpp"
#include "metaballs.hpp"
#include "parallel.hpp"
#include "parameter_map.hpp"
#include "patch.hpp"
#include "quadric.hpp"
#include "ray_patch.hpp"
#include "trim.hpp"
#include "trim_cells.hpp"

namespace illustrator {

// A whole face met in closed form is one BVH primitive when it has at least this many
// patches (group_whole_faces). A ray through a sphere's box passes about half of its
// octants' boxes, each a box test, a slab test and a look at the face's roots; grouped,
// it pays one box test. With fewer patches the patches' boxes and slabs cull better
// than they cost: a cylinder's four quarters drop the rays through the corners of its
// box (callgrind, instructions a ray in RayScene::intersect: revolved_sphere.step 1086
// -> 762; grouping four patches too, io1-ug-214.stp 3078 -> 3504 and
// conical-surface.step 2098 -> 2296).
constexpr std::size_t kMinGroupMembers = 6;
// At most this many: a whole face's members are the bits of a 64-bit word (WholeFace).
// A face of more patches is not grouped, and its sub-patches are primitives of their own.
constexpr std::size_t kMaxGroupMembers = 64;

// A face's angle parameter spanning 2 pi less this is a full turn (full_turn): source
// parameter ranges are 2 pi to a few ulps.
constexpr double kFullTurnSlack = 1e-9;

// Pre-splitting: a sub-patch is flat enough when no control point lies farther than this
// fraction of its box diagonal from the chords of its rows and columns; deeper splits
// than kMaxSplitDepth per direction only add BVH leaves.
constexpr double kSubPatchFlatness = 0.05;
constexpr int kMaxSplitDepth = 4;

// Candidate regions one sub-patch may return for one ray (a ray meets a bicubic patch at
// most 18 times; sub-patches far less).
constexpr int kMaxCandidatesPerPatch = 32;

// Hits of one patch whose t agree to this fraction of the ray's scale are one hit found
// twice (on the shared boundary of two sub-patches).
constexpr double kDuplicateHit = 1e-12;

// A patch side on the boundary of its face's parameter box is extended by the face's
// tolerance (as a parameter step through the side's speed), at most by this fraction of
// the patch. Two faces sharing an edge meet only within their tolerance, and a ray
// through the gap between their patches must still cross there (the trim test accepts
// hits that near a loop, but only the patches' surfaces are searched). A hit on such an
// extension stands for a crossing only where the ray meets no face properly there and
// another face's extension in the same sense (extension_counts): outside a convex edge
// or inside a concave one, the two extensions are crossed in opposite senses. The
// extensions are searched as strips of their own, so that the patches' own hits stay
// as they are (a grown net changes which rays running along its side meet it).
constexpr double kMaxPatchExtension = 1e-4;

// A tolerant hit (accepted only within its face's tolerance of the face's boundary) and
// a neighbour's hit close to it may be one crossing of the surface. The neighbour's is
// looked for within this many times the two faces' tolerances along the ray (rays
// meeting it at more than ~4 degrees), and the search repeats at most this often when
// that hit lies before the query's start (it was reported already).
constexpr double kTolerantReach = 16.0;
constexpr int kMaxTolerantRounds = 4;

// A sub-patch's trim cells cover the parameters its hits may take, which stray from the
// clipped region by at most the Newton reach: padded by this many reaches.
constexpr double kCellReachPad = 2.0;

// The face's tolerance as a parameter distance at a hit is its 3D tolerance over the
// surface's speed there; over a sub-patch it is bounded from the speed at this many
// samples per side (a flat sub-patch's speed varies slowly), by this factor above the
// largest sampled value, where the sampled speeds vary by no more than kSpeedSpread
// (towards a pole the speed vanishes and samples bound nothing).
constexpr int kSpeedSamples = 4;
constexpr double kNearMargin = 64.0;
constexpr double kSpeedSpread = 4.0;

// Checking a face's quadric against its patches (drop_unfaithful_quadrics): steps per
// patch side (kQuadricChecks + 1 points), and the agreement asked of points (relative to their distance from the
// frame's origin: conversion rounds to a few ulps of it) and of patch parameters.
constexpr int kQuadricChecks = 2;
constexpr double kQuadricAgreement = 1e-9;
constexpr double kQuadricParameterAgreement = 1e-6;

// BVH traversal stack.
constexpr int kTraversalStack = 96;

// Sub-patches whose box holds the ray's start, set aside until the rest of the tree is
// done (see traverse); beyond this many they are clipped in turn.
constexpr int kDeferredCapacity = 32;

// A patch's normal and its quadric's agree where the cosine of their angle is within
// this of 1 at (kQuadricNormalChecks - 1)^2 inner points of the patch (a faithful
// conversion agrees to rounding; quadric_signs).
constexpr double kQuadricNormalAgreement = 1e-9;
constexpr int kQuadricNormalChecks = 4;

// Where the normal vanishes (a collapsed patch edge), it is taken this far inside the
// patch: close enough to be the limit at double precision, far enough for nonzero
// partials.
constexpr double kPoleStep = 1e-7;

// Partials this much shorter than each other, or this nearly parallel, mark a
// collapsed patch edge (the normal is then only defined as a limit).
constexpr double kDegenerateNormal = 1e-9;

// How far past a patch's boundary Newton may step: a root on the boundary (a seam
// between patches) is approached from either side by rounding, and at a grazing angle
// the clipped region's centre that would otherwise stand is far off along the ray
// (1e-7 in parameter is 5e-8 in t at 1e-4 rad). Far below the region size, so a root
// really beyond the boundary is still the neighbour's.
constexpr double kSeamSlack = 1e-12;
// A touch of a ray with a torus is placed to about sqrt(eps) of its size: one on a side
// of a patch (a ray in the plane tangent to the torus's top circle, the patches'
// boundary) lands outside it by up to that much, in patch parameter a few 1e-6 on small
// tubes. Within this slack it is taken into the sub-patch, clamped to its side; the
// face's trims then decide, as for any hit near an edge.
constexpr double kTouchSlack = 1e-5;

// A slab bounding a sub-patch: lo <= normal . X <= hi. The sub-patches are flat, so
// along their normal the slab is far thinner than their box: it drops rays that pass
// the box beside the surface before any clipping.
struct Slab {
  Vec3 normal{};
  double lo = -INFINITY, hi = INFINITY;
};

// Narrow [enter, leave] to where o + t d lies in the slab; false if nothing is left.
inline bool ray_slab(const Slab& s, Vec3 o, Vec3 d, double& enter, double& leave) {
  const double a = dot(s.normal, o), b = dot(s.normal, d);
  if (b == 0.0) return a >= s.lo && a <= s.hi;
  const double t0 = (s.lo - a) / b, t1 = (s.hi - a) / b;
  enter = std::max(enter, std::min(t0, t1));
  leave = std::min(leave, std::max(t0, t1));
  return enter <= leave;
}

// The faces a ray starts on, -1 for none (a drawing line's own face and the two faces of
// its edge): clipped in tree order, their sub-patches converge on the start, or on the whole
// stretch where the ray runs along one of them (the bottom edge of a wall seen from
// above: 200 clipping steps a sub-patch, along a curve of roots), and their hits are the
// likeliest to be grazes. Like the sub-patches holding the start, they wait until the
// rest of the tree is done, so that a hit found elsewhere (any_hit) or a lowered limit
// spares them.
struct StartFaces {
  int face[3] = {-1, -1, -1};
  // Hits on face[0] (a silhouette point's own face) count only from this ray parameter
  // on: nearer ones are the ray's tangency at its start, a graze to the caller. Its
  // clipping, linear on that double root, then drops what lies wholly before (RayFrom).
  double own_from = 0.0;
  bool holds(int f) const { return f >= 0 && (f == face[0] || f == face[1] || f == face[2]); }
};

struct RayHit {
  double t = std::numeric_limits<double>::infinity();
  int face = -1, patch = -1;
  int sub = -1;  // the sub-patch it lies on (RayScene::intersect's `first`), -1 for a ball
  double u = std::numeric_limits<double>::quiet_NaN(), v = std::numeric_limits<double>::quiet_NaN();
  Vec3 normal{};
  int iterations = 0;
  bool tolerant = false;  // on the face only within its tolerance of the face's boundary
  bool rim = false;       // on the face (not tolerant), within its tolerance of its boundary,
                          // where its crossing may have been reported (candidate_hit)
  bool beyond = false;    // on the extension of its patch past the face's parameter box
};

struct SceneArrays {
  std::vector<double> patch_points;  // homogeneous, 4 per control point
  std::vector<int> patch_first, patch_m, patch_n, patch_face;
  std::vector<ParameterMap> u_map, v_map;
  std::vector<std::uint8_t> face_reversed;
  std::vector<double> face_tolerance;  // 3D distance within which a hit counts as on a face
  std::vector<int> face_body;          // the solid (or shell) a face bounds
  std::vector<Quadric> face_quadric;   // kind none: the face is met by clipping its patches
  std::vector<double> trim_points;     // (w u, w v, w) per control point
  std::vector<int> seg_first, seg_degree, loop_first, face_first;
};

class RayScene {
 public:
  explicit RayScene(SceneArrays a) : a_(std::move(a)) {
    for (std::size_t k = 0; k < a_.seg_degree.size(); ++k)
      segment_boxes_.push_back(segment_box(a_.trim_points.data() + 3 * std::size_t(a_.seg_first[k]),
                                           a_.seg_degree[k]));
    trims_ = {a_.trim_points.data(), segment_boxes_.data(), a_.seg_first.data(), a_.seg_degree.data(),
              a_.loop_first.data(), a_.face_first.data()};
    for (double tol : a_.face_tolerance) max_tolerance_ = std::max(max_tolerance_, tol);
    drop_unfaithful_quadrics();
    domains_ = patch_domains();
    quadric_sign_ = quadric_signs();
    // Each patch's sub-patches and trim trees are built on their own, on all cores, and
    // then joined in patch order: the scene is the same as built one patch after another.
    std::vector<SubPatches> built(a_.patch_m.size());
    parallel_for(built.size(), [&](std::size_t k) {
      const int p = int(k);
      SubPatches& out = built[k];
      split_patch(out, p, 0.0, 1.0, 0.0, 1.0, 0, 0, false);
      // The extensions are strips of their own (the patch's sub-patches, and so its own
      // hits, stay as they are); the strips along s take the corners.
      const Domain& e = domains_[p];
      if (e.s0 < 0.0) split_patch(out, p, e.s0, 0.0, e.t0, e.t1, 0, 0, true);
      if (e.s1 > 1.0) split_patch(out, p, 1.0, e.s1, e.t0, e.t1, 0, 0, true);
      if (e.t0 < 0.0) split_patch(out, p, 0.0, 1.0, e.t0, 0.0, 0, 0, true);
      if (e.t1 > 1.0) split_patch(out, p, 0.0, 1.0, 1.0, e.t1, 0, 0, true);
    });
    for (const SubPatches& part : built) {
      const int points = int(sub_points_.size()), cells = cells_.append(part.cells);
      for (SubPatch sp : part.subs) {
        sp.first += points;
        if (sp.cells >= 0) sp.cells += cells;
        subs_.push_back(sp);
      }
      sub_points_.insert(sub_points_.end(), part.points.begin(), part.points.end());
    }
    const std::vector<int> leaves = group_whole_faces();
    std::vector<Box3> boxes(leaves.size());
    for (std::size_t k = 0; k < leaves.size(); ++k) boxes[k] = subs_[leaves[k]].box;
    bvh_ = BVH(boxes);
    for (int k : bvh_.order()) leaf_order_.push_back(leaves[k]);
  }

  int patch_count() const { return int(a_.patch_m.size()); }

  // Faces met in closed form (the rest by clipping their patches).
  int quadric_face_count() const {
    int count = 0;
    for (const Quadric& q : a_.face_quadric) count += q.kind != QuadricKind::none;
    return count;
  }

  // The scene's metaballs, answered by the same queries as the patches (set once,
  // before any query).
  void set_metaballs(MetaballField balls) { balls_ = std::move(balls); }
  const MetaballField& metaballs() const { return balls_; }

  // Is (u, v) inside face f's trim loops, or within (eps_u, eps_v) of one?
  bool inside(int face, double u, double v, double eps_u, double eps_v) const {
    int iterations = 0;
    return inside_trim(trims_, face, u, v, eps_u, eps_v, iterations);
  }
  int face_count() const { return int(a_.face_reversed.size()); }
  // The 3D distance within which the source places face f's trims and its neighbours'.
  double face_tolerance(int face) const { return a_.face_tolerance[face]; }
  int sub_patch_count() const { return sub_patches_; }

  // Nearest hit (or, with any_hit, the first one found) of o + t d with t_min < t < t_max.
  // Faces meet only within their tolerances: where the nearest hit is a tolerant one and
  // another face's hit is the same crossing (crossing_partner), the farther one stands
  // for it, so that a walk along the ray counts it once: a partner before t_min was
  // reported already (or is the ray's start), and the tolerant hit is skipped. So is a
  // rim hit (on its face, within its tolerance of the boundary) whose partner was
  // reported: two faces overlap at their edge within their tolerances (as1-oc-214: a
  // plane and a B-spline met 8e-6 apart, tolerances 2.6e-5); otherwise it stands, as the
  // nearer of the two.
  // A tolerant hit with a neighbour's hit in the other sense near it counts: the two are
  // the ray cutting an edge, in and out. One with no neighbour's hit near it at all
  // counts where the hits of its body before and after it cross in the other sense:
  // there the neighbour's hit was lost (a source whose edges lie off its surfaces by
  // more than its tolerances); where they cross in its sense, the ray passes outside the
  // face's edge within its tolerance, and the neighbour's surface is not met (outside a
  // convex edge; counted, it was an entry with no exit).
  // `starts`: the faces the ray starts on, if known (StartFaces); the order of the
  // search only, which an any-hit query's answer may depend on.
  RayHit intersect(const Vec3& o, const Vec3& d, double t_min, double t_max, bool any_hit,
                   const StartFaces& starts = {}) const {
    int iterations = 0;
    RayHit best = nearest(o, d, t_min, t_max, any_hit, iterations, -1, starts);
    for (int round = 0; round < kMaxTolerantRounds && !any_hit && (best.tolerant || best.rim); ++round) {
      TolerantNeighbours near;
      const RayHit partner = crossing_partner(o, d, best, t_min, t_max, near, iterations);
      if (near.reported) {  // its crossing was counted already: the next hit
        best = nearest(o, d, best.t, t_max, false, iterations, -1, starts);
        continue;
      }
      if (best.rim) break;  // on its face, it stands
      if (near.paired) {
        if (partner.face >= 0) best = partner;
        break;
      }
      if (near.crossed) break;  // an edge cut, in and out
      // A lone tolerant hit: the hits before and after it along the whole line say
      // whether it is a crossing (the senses of a closed surface's crossings alternate,
      // and the line starts and ends outside): those of its body (the bodies of an
      // assembly overlap), strays of its sense left out (left_out).
      const bool entering = dot(best.normal, d) < 0.0;
      RayHit next, after;
      hits_after(o, d, best, next, after, iterations);
      if (after.face >= 0 ? (dot(after.normal, d) < 0.0) != entering : !entering) {
        bool stray_before = false;
        const RayHit last = last_before(o, d, best, iterations, stray_before);
        // Two lone tolerant hits in one sense in a row are judged alike, each leaving
        // the other out: the first stands for the crossing (Gemini: plane 39 and
        // B-spline 41 left 0.071 apart, each past its edge).
        if ((last.face >= 0 ? (dot(last.normal, d) < 0.0) != entering : entering) && !stray_before)
          break;
      }
      best = next.t < t_max ? next : RayHit{};
    }
    if (!balls_.empty() && !(any_hit && best.face >= 0)) {
      // Balls only in front of the nearest patch hit.
      const MetaballHit ball = balls_.intersect(o, d, t_min, std::min(t_max, best.t));
      iterations += ball.iterations;
      if (ball.t < best.t) best = metaball_hit(ball);
    }
    best.iterations = iterations;
    return best;
  }

  // The first hit found of o + t d with t_min < t < t_max on sub-patch `sub` alone (a
  // hit's `sub`), as the any-hit query would take it there; face -1 if none.
  RayHit any_hit_on(int sub, Vec3 o, Vec3 d, double t_min, double t_max) const {
    int iterations = 0;
    RayHit h = nearest(o, d, t_min, t_max, true, iterations, sub);
    h.iterations = iterations;
    return h;
  }

  // Every hit with t_min < t < t_max, ascending in t, into `out` (cleared first). A hit
  // on the boundary between two sub-patches of one patch is found by both and kept once;
  // hits of different faces at one point (a shared edge) are all kept.
  int intersect_all(Vec3 o, Vec3 d, double t_min, double t_max, std::vector<RayHit>& out) const {
    out.clear();
    int iterations = 0;
    traverse(o, d, t_min, t_max, iterations, true, [&](const RayHit& h, double&) {
      out.push_back(h);
      return false;
    });
    std::sort(out.begin(), out.end(), [](const RayHit& a, const RayHit& b) { return a.t < b.t; });
    const double scale = length(o) + std::sqrt(dot(d, d)) * (std::isfinite(t_max) ? std::fabs(t_max) : 0.0);
    // Several patches meeting at one point (a pole) interleave their hits there, so a
    // repeat is looked for among all kept hits at that t, not only the last one.
    std::size_t kept = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const double tol = kDuplicateHit * (scale + std::fabs(out[i].t));
      bool repeat = false;
      for (std::size_t k = kept; k > 0 && out[i].t - out[k - 1].t <= tol && !repeat; --k)
        repeat = out[k - 1].patch == out[i].patch;
      if (!repeat) out[kept++] = out[i];
    }
    out.resize(kept);
    if (!balls_.empty()) {
      std::vector<MetaballHit> crossings;
      iterations += balls_.intersect_all(o, d, t_min, t_max, crossings);
      for (const MetaballHit& b : crossings) out.push_back(metaball_hit(b));
      std::inplace_merge(out.begin(), out.begin() + kept, out.end(),
                         [](const RayHit& a, const RayHit& b) { return a.t < b.t; });
    }
    return iterations;
  }

 private:
  static RayHit metaball_hit(const MetaballHit& b) {
    RayHit h;
    h.t = b.t;
    h.face = kMetaballFace;
    h.normal = b.normal;
    return h;
  }

  struct SubPatch {
    int patch;
    double s0, s1, t0, t1;  // region of the patch
    bool extension;         // a strip of the patch's extension (kMaxPatchExtension)
    int m, n;
    int first;  // offset (in doubles) of its control points in sub_points_
    double scale;
    Box3 box;
    Slab slab;
    TrimCell side = TrimCell::inside;  // of all its points, unless it has a tree of cells
    int cells = -1;                    // root of its tree in cells_, or -1
    // Its patch's face, and whether that face is met in closed form (a quadric): kept
    // here because the traversal asks for every sub-patch it passes.
    int face = -1;
    bool closed_form = false;
    // A whole face's entry (group_whole_faces): its index in whole_faces_, -1 for a
    // sub-patch; patch is -1.
    int whole = -1;
  };

  // A whole face's entry: its members (its patches' sub-patches), and the distinct u and
  // v windows of their patches (member_window), each with the members it holds as bits.
  // The members that may hold a root are those of a u window and a v window holding it:
  // a sphere's 8 octants have 4 u and 2 v windows, 6 tests a root, where testing each
  // member's pair took 220 instructions a hit (revolved_sphere.step, callgrind).
  struct WholeFace {
    int first_member = 0, member_count = 0;  // group_members_[first, first + count)
    int first_window = 0, u_windows = 0, v_windows = 0;  // face_windows_: u's, then v's
  };

  // The BVH's primitives (indices into subs_): every sub-patch, except that the patches
  // of a face met in closed form without trim loops (a whole sphere, a torus) are one
  // primitive where they are kMinGroupMembers or more, an entry of their own appended to
  // subs_. Such a face's patches are never split (split_patch), the ray's roots are the
  // face's surface's, and a root's face parameters tell which patch holds it: a ray
  // through a sphere then tests one box and solves once, instead of walking eight
  // octants' boxes and slabs and placing its roots in each octant it passes. The
  // extension strips stay primitives of their own (they stand for gaps between faces).
  std::vector<int> group_whole_faces() {
    std::vector<std::vector<int>> of_face(face_count());
    for (int k = 0; k < int(subs_.size()); ++k) {
      const SubPatch& sp = subs_[k];
      // Whole patches (split_patch leaves such faces' patches so): clip_whole_face places
      // a root in a member's patch parameters as its sub-patch's.
      const bool whole_patch = sp.s0 == 0.0 && sp.s1 == 1.0 && sp.t0 == 0.0 && sp.t1 == 1.0;
      if (!sp.extension && whole_patch && whole_closed_form(sp.face)) of_face[sp.face].push_back(k);
    }
    std::vector<std::uint8_t> grouped(subs_.size(), 0);
    std::vector<SubPatch> entries;
    for (const std::vector<int>& members : of_face) {
      if (members.size() < kMinGroupMembers || members.size() > kMaxGroupMembers) continue;
      SubPatch entry = subs_[members.front()];
      entry.patch = -1;
      entry.box = Box3{};
      entry.slab = Slab{};  // unbounded: the members' slabs differ
      entry.whole = int(whole_faces_.size());
      WholeFace whole;
      whole.first_member = int(group_members_.size());
      whole.member_count = int(members.size());
      std::vector<ParameterWindow> u_windows, v_windows;
      std::vector<std::uint64_t> u_members, v_members;
      // The window's index in `windows`, appended if new, with member m's bit set.
      auto note = [](const ParameterWindow& w, int m, std::vector<ParameterWindow>& windows,
                     std::vector<std::uint64_t>& holds) {
        std::size_t at = 0;
        while (at < windows.size() && !windows[at].same(w)) ++at;
        if (at == windows.size()) {
          windows.push_back(w);
          holds.push_back(0);
        }
        holds[at] |= std::uint64_t(1) << m;
      };
      for (int m = 0; m < whole.member_count; ++m) {
        const int k = members[m];
        entry.box.grow(subs_[k].box);
        group_members_.push_back(k);
        note(member_window(subs_[k].patch, true), m, u_windows, u_members);
        note(member_window(subs_[k].patch, false), m, v_windows, v_members);
        grouped[k] = 1;
      }
      whole.first_window = int(face_windows_.size());
      whole.u_windows = int(u_windows.size());
      whole.v_windows = int(v_windows.size());
      face_windows_.insert(face_windows_.end(), u_windows.begin(), u_windows.end());
      face_windows_.insert(face_windows_.end(), v_windows.begin(), v_windows.end());
      window_members_.insert(window_members_.end(), u_members.begin(), u_members.end());
      window_members_.insert(window_members_.end(), v_members.begin(), v_members.end());
      whole_faces_.push_back(whole);
      entries.push_back(entry);
    }
    // The entries go after the sub-patches, whose indices (a hit's `sub`) stay as they are.
    sub_patches_ = int(subs_.size());
    std::vector<int> leaves;
    for (int k = 0; k < int(subs_.size()); ++k)
      if (!grouped[k]) leaves.push_back(k);
    for (const SubPatch& entry : entries) {
      leaves.push_back(int(subs_.size()));
      subs_.push_back(entry);
    }
    return leaves;
  }

  // Patch p's interval of its face's u (along_u) or v parameter, widened by twice the
  // most a root's patch parameter may stray (kTouchSlack) in face parameter: the map's
  // largest derivative, at an end or the middle (each map's is monotonic or symmetric).
  ParameterWindow member_window(int p, bool along_u) const {
    const ParameterMap& map = along_u ? a_.u_map[p] : a_.v_map[p];
    const double speed = std::max({std::fabs(map.derivative(0.0)), std::fabs(map.derivative(0.5)),
                                   std::fabs(map.derivative(1.0))});
    const Quadric& q = a_.face_quadric[a_.patch_face[p]];
    return ParameterWindow(angle_parameter(q, along_u), map.lo, map.hi, 2.0 * kTouchSlack * speed);
  }

  // Is face f met in closed form and without trim loops (its patches never split)?
  bool whole_closed_form(int f) const {
    return a_.face_quadric[f].kind != QuadricKind::none && trims_.face_first[f] == trims_.face_first[f + 1];
  }

  RayHit nearest(const Vec3& o, const Vec3& d, double t_min, double t_max, bool any_hit,
                 int& iterations, int only = -1, const StartFaces& starts = {}) const {
    RayHit best;
    traverse(
        o, d, t_min, t_max, iterations, true,
        [&](const RayHit& h, double& limit) {
          best = h;
          limit = h.t;  // only nearer hits matter from now on
          return any_hit;
        },
        only, starts);
    return best;
  }

  // Other patches' hits near a tolerant hit `b` (within both faces' tolerances of the
  // other's tangent plane, and kTolerantReach of them along the ray). `paired`: one
  // crosses the surface in b's sense (in or out; a ray's crossings of a closed surface
  // alternate), with no crossing in the other sense between the two, so that both are
  // one crossing; extension hits count, judged or not (the neighbour's patch may end at
  // the edge). `reported`: such a hit lies before the query's start t_min. `crossed`: a
  // hit on a face proper crosses in the other sense within both tolerances of b's
  // point.
  struct TolerantNeighbours {
    bool paired = false, reported = false, crossed = false;
  };

  // The paired hit after the tolerant hit `b` nearest to it (face -1 if none), and what
  // the neighbours are (TolerantNeighbours).
  // Out of line, as extension_counts: both run for tolerant hits only, and inlined into
  // intersect they made its common path (one walk, no tolerant hit) longer: 42 fewer
  // instructions per ray on every class of ray of revolved_sphere.step (callgrind).
  [[gnu::noinline]] RayHit crossing_partner(const Vec3& o, const Vec3& d, const RayHit& b, double t_min,
                                            double t_max, TolerantNeighbours& near, int& iterations) const {
    const double len = length(d), tol_b = a_.face_tolerance[b.face];
    const double reach = kTolerantReach * (tol_b + max_tolerance_) / len;
    const Vec3 pb = o + b.t * d;
    const bool entering = dot(b.normal, d) < 0.0;
    // Is h's point within both faces' tolerances of b's, along the ray?
    auto close = [&](const RayHit& h) { return std::fabs(h.t - b.t) * len <= tol_b + a_.face_tolerance[h.face]; };
    // The nearest crossings in the other sense on either side of b, and the nearest
    // same-sense neighbours: before t_min (reported), between t_min and b, after b.
    double other_before = -INFINITY, other_after = INFINITY, reported = -INFINITY, before = -INFINITY;
    bool grazed = false;  // b's own face met again in the other sense, within both tolerances
    RayHit partner;
    traverse(o, d, b.t - reach, std::min(t_max, b.t + reach), iterations, false,
             [&](const RayHit& h, double&) {
               // Another patch of b's face (across a seam) is a neighbour as well.
               if (h.patch == b.patch) return false;
               const bool other_sense = (dot(h.normal, d) < 0.0) != entering;
               // A crossing in the other sense parts b from same-sense hits beyond it
               // (Gemini: B-spline 36 left, cylinder 10 entered 0.1 later and cone 22
               // left 0.15 after that; the cone is no partner of the B-spline).
               if (other_sense && !h.beyond) {
                 if (h.t > b.t) other_after = std::min(other_after, h.t);
                 else other_before = std::max(other_before, h.t);
               }
               const double gap = std::fabs(dot(h.normal, pb - (o + h.t * d)));
               if (gap > tol_b + a_.face_tolerance[h.face]) return false;
               if (other_sense) {
                 // The ray cuts the edge of two faces: the two points are within the
                 // faces' tolerances of each other (farther apart, b is a stray of b's
                 // surface past its face, and the other hit crosses on its own). b's
                 // own face met again is no edge (boxed_sphere: B-spline 51 left past
                 // its edge and entered 0.065 later; the sense rule decides there), and
                 // within both tolerances it makes b one of a graze's pair of hits, no
                 // crossing of an edge at all (boxed_sphere: B-spline 99 met in and out
                 // 0.035 apart past its edge, tolerance 0.059, after cylinder 93's entry).
                 near.crossed = near.crossed || (h.face != b.face && !h.beyond && close(h));
                 grazed = grazed || (h.face == b.face && close(h));
                 return false;
               }
               // A rim hit's partner lies within both tolerances of it along the ray: two
               // faces overlapping at their edge (farther along a grazing ray, a hit in
               // the same sense is another crossing, with one between them lost).
               if (b.rim && !close(h)) return false;
               if (h.t <= t_min) reported = std::max(reported, h.t);
               else if (h.t < b.t) before = std::max(before, h.t);
               else if (partner.face < 0 || h.t < partner.t) partner = h;
               return false;
             });
    // Gemini: cone 22 entered, B-spline 23 left 0.023 later and cylinder 10 entered
    // 0.0009 after that, tolerances 0.018: the cone's hit is within both of the
    // cylinder's, but the line left between them.
    near.crossed = near.crossed && !grazed;
    near.reported = reported > other_before;
    if (partner.face >= 0 && !(partner.t < other_after)) partner = RayHit{};
    near.paired = near.reported || before > other_before || partner.face >= 0;
    return partner;
  }

  // Does h leave the sense rule's count of the lone tolerant hit b's crossings out? Hits
  // of other bodies do (crossings alternate body by body: bodies of an assembly
  // overlap), and so do strays of b's sense: a tolerant hit crossing as b does, next to
  // b, meets b on one side in its own sense and does not count when judged in turn.
  bool left_out(const RayHit& h, const RayHit& b, bool entering, const Vec3& d) const {
    return a_.face_body[h.face] != a_.face_body[b.face] || (h.tolerant && (dot(h.normal, d) < 0.0) == entering);
  }

  // The farthest hit of the line o + t d before the hit `b` (t < b.t) that is neither b
  // found again (on b's patch in b's sense, within b's face tolerance of it) nor left
  // out of b's count (left_out), face -1 if none; `stray_before`: the nearest hit of b's
  // body before b is a stray of b's sense. In the other sense, a hit that near is a
  // crossing of its own (boxed_sphere: a line entering cylinder 56 and leaving it 0.012
  // later, tolerance 0.055). Out of line as crossing_partner: for lone tolerant hits
  // only.
  [[gnu::noinline]] RayHit last_before(const Vec3& o, const Vec3& d, const RayHit& b, int& iterations,
                                       bool& stray_before) const {
    const double again = a_.face_tolerance[b.face] / length(d);
    const bool entering = dot(b.normal, d) < 0.0;
    auto found_again = [&](const RayHit& h) {
      return h.patch == b.patch && b.t - h.t <= again && (dot(h.normal, d) < 0.0) == entering;
    };
    RayHit last, nearest_of_body;
    traverse(o, d, -INFINITY, b.t, iterations, true, [&](const RayHit& h, double&) {
      if (!(h.t < b.t) || found_again(h) || a_.face_body[h.face] != a_.face_body[b.face]) return false;
      if (nearest_of_body.face < 0 || h.t > nearest_of_body.t) nearest_of_body = h;
      if (!left_out(h, b, entering, d) && (last.face < 0 || h.t > last.t)) last = h;
      return false;
    });
    stray_before = nearest_of_body.face >= 0 && left_out(nearest_of_body, b, entering, d);
    return last;
  }

  // The nearest hit after the hit `b` (`next`) and the nearest not left out of b's count
  // (`after`, left_out), face -1 if none, in one walk: the limit follows `after`, and
  // `next`, if another, lies before it.
  [[gnu::noinline]] void hits_after(const Vec3& o, const Vec3& d, const RayHit& b, RayHit& next, RayHit& after,
                                    int& iterations) const {
    const bool entering = dot(b.normal, d) < 0.0;
    next = after = RayHit{};
    traverse(o, d, b.t, INFINITY, iterations, true, [&](const RayHit& h, double& limit) {
      if (next.face < 0 || h.t < next.t) next = h;
      if (!left_out(h, b, entering, d)) {
        after = h;
        limit = h.t;
      }
      return false;
    });
  }

  // Does the extension hit `e` stand for a crossing? Only if, within the reach of a
  // tolerant hit, no hit on a patch proper crosses in its sense near its point, and an
  // extension of another face does (see kMaxPatchExtension). The neighbours are looked
  // for before the query's start too: a crossing reported already is not repeated.
  [[gnu::noinline]] bool extension_counts(const Vec3& o, const Vec3& d, const RayHit& e,
                                          int& iterations) const {
    const double tol_e = a_.face_tolerance[e.face];
    const double reach = kTolerantReach * (tol_e + max_tolerance_) / length(d);
    const Vec3 pe = o + e.t * d;
    const bool entering = dot(e.normal, d) < 0.0;
    bool paired = false, covered = false;
    traverse(o, d, e.t - reach, e.t + reach, iterations, false, [&](const RayHit& h, double&) {
      if ((dot(h.normal, d) < 0.0) != entering) return false;
      if (std::fabs(dot(h.normal, pe - (o + h.t * d))) > tol_e + a_.face_tolerance[h.face]) return false;
      if (!h.beyond) covered = true;
      else if (h.face != e.face) paired = true;
      return covered;
    });
    return paired && !covered;
  }

  const double* patch_net(int p) const { return a_.patch_points.data() + 4 * std::size_t(a_.patch_first[p]); }

  // A patch's parameters grown where a side lies on the boundary of the face's parameter
  // box (kMaxPatchExtension); [0, 1]^2 where none does.
  struct Domain {
    double s0 = 0.0, s1 = 1.0, t0 = 0.0, t1 = 1.0;
    // Sides that are poles (collapsed to a point), extended all the same on faces met in
    // closed form: bit 0 s = 0, bit 1 s = 1, bit 2 t = 0, bit 3 t = 1.
    unsigned poles = 0;
    // How far past the patch (s, t) lies, over the sides that are not poles and over
    // the poles (0 where inside).
    void past(double s, double t, double& sides, double& at_poles) const {
      const double by[4] = {-s, s - 1.0, -t, t - 1.0};
      sides = at_poles = 0.0;
      for (int k = 0; k < 4; ++k) {
        double& worst = poles & (1u << k) ? at_poles : sides;
        worst = std::max(worst, by[k]);
      }
    }
  };

  // Of the side of the net where the `along_u` parameter is `end` (0 or 1): the largest
  // speed across it (the degree times the longest control leg leaving it) and its own
  // extent (the largest distance of its control points from its first), Cartesian.
  static void side_measures(const double* net, int m, int n, bool along_u, int end, double& speed,
                            double& extent) {
    const int deg = along_u ? m : n, count = along_u ? n : m;
    auto at = [&](int i, int j) {
      const double* q = along_u ? net + 4 * (i * (n + 1) + j) : net + 4 * (j * (n + 1) + i);
      return Vec3{q[0] / q[3], q[1] / q[3], q[2] / q[3]};
    };
    const int a = end == 0 ? 0 : deg, b = end == 0 ? 1 : deg - 1;
    speed = extent = 0.0;
    for (int j = 0; j <= count; ++j) {
      speed = std::max(speed, deg * length(at(a, j) - at(b, j)));
      extent = std::max(extent, length(at(a, j) - at(a, 0)));
    }
  }

  // Does a face of this surface whose u (along_u) or v parameter spans `span` go all
  // the way round? Only angles do (a sphere's v spans half a turn at most).
  static bool full_turn(const Quadric& q, bool along_u, double span) {
    return angle_parameter(q, along_u) && span >= 2.0 * M_PI - kFullTurnSlack;
  }

  std::vector<Domain> patch_domains() const {
    const int faces = face_count(), patches = patch_count();
    std::vector<double> lo_u(faces, INFINITY), hi_u(faces, -INFINITY), lo_v(faces, INFINITY),
        hi_v(faces, -INFINITY);
    for (int p = 0; p < patches; ++p) {
      const int f = a_.patch_face[p];
      lo_u[f] = std::min({lo_u[f], a_.u_map[p].lo, a_.u_map[p].hi});
      hi_u[f] = std::max({hi_u[f], a_.u_map[p].lo, a_.u_map[p].hi});
      lo_v[f] = std::min({lo_v[f], a_.v_map[p].lo, a_.v_map[p].hi});
      hi_v[f] = std::max({hi_v[f], a_.v_map[p].lo, a_.v_map[p].hi});
    }
    std::vector<Domain> out(patches);
    for (int p = 0; p < patches; ++p) {
      const int f = a_.patch_face[p], m = a_.patch_m[p], n = a_.patch_n[p];
      const double tol = a_.face_tolerance[f];
      auto grow = [&](bool along_u, int end, double owner, double lo, double hi, unsigned side) {
        if (owner != lo && owner != hi) return 0.0;  // inside the face: its neighbour patch follows
        // A face met in closed form all the way round an angle meets itself at the seam,
        // exactly (the angle of a root is found, not bounded): no other face borders it there.
        if (full_turn(a_.face_quadric[f], along_u, hi - lo)) return 0.0;
        double speed, extent;
        side_measures(patch_net(p), m, n, along_u, end, speed, extent);
        // A collapsed side (a pole) borders no other face; beyond it the patch folds back
        // over itself, and a pole inside the net would stall clipping. A face met in
        // closed form is not clipped, and its pole may be a vertex shared with its
        // neighbours, which a line through it must still cross (nist_ftc_10: a cone's
        // apex, the ray's root 5e-12 past its patches in v).
        if (extent <= tol) {
          if (a_.face_quadric[f].kind == QuadricKind::none) return 0.0;
          out[p].poles |= side;
        }
        return speed > tol / kMaxPatchExtension ? tol / speed : kMaxPatchExtension;
      };
      const ParameterMap &mu = a_.u_map[p], &mv = a_.v_map[p];
      out[p].s0 = -grow(true, 0, mu.lo, lo_u[f], hi_u[f], 1u);
      out[p].s1 = 1.0 + grow(true, 1, mu.hi, lo_u[f], hi_u[f], 2u);
      out[p].t0 = -grow(false, 0, mv.lo, lo_v[f], hi_v[f], 4u);
      out[p].t1 = 1.0 + grow(false, 1, mv.hi, lo_v[f], hi_v[f], 8u);
    }
    return out;
  }


  // Largest distance of a control point from the chords of its rows (along u) or of its
  // columns (along v), Cartesian.
  static double bending(const double* net, int m, int n, bool along_u) {
    double worst = 0.0;
    const int a = along_u ? n : m, b = along_u ? m : n;
    for (int j = 0; j <= a; ++j) {
      auto at = [&](int i) {
        const double* q = along_u ? net + 4 * (i * (n + 1) + j) : net + 4 * (j * (n + 1) + i);
        return Vec3{q[0] / q[3], q[1] / q[3], q[2] / q[3]};
      };
      const Vec3 p0 = at(0), p1 = at(b);
      for (int i = 1; i < b; ++i) {
        const Vec3 lin = p0 + (double(i) / b) * (p1 - p0);
        worst = std::max(worst, length(at(i) - lin));
      }
    }
    return worst;
  }

  // One patch's sub-patches: their control points (SubPatch::first counts from the
  // start of `points`) and trim trees (SubPatch::cells are roots in `cells`).
  struct SubPatches {
    std::vector<SubPatch> subs;
    std::vector<double> points;
    TrimCells cells;
  };

  void split_patch(SubPatches& out, int p, double s0, double s1, double t0, double t1, int du, int dv,
                   bool extension) const {
    const int m = a_.patch_m[p], n = a_.patch_n[p];
    double net[4 * kMaxNetPoints];
    restrict_net(patch_net(p), m, n, 4, s0, s1, t0, t1, net);
    Box3 box;
    double scale = 0.0;
    for (int k = 0; k < (m + 1) * (n + 1); ++k) {
      const double c[3] = {net[4 * k] / net[4 * k + 3], net[4 * k + 1] / net[4 * k + 3],
                           net[4 * k + 2] / net[4 * k + 3]};
      box.grow(c);
      scale = std::max({scale, std::fabs(c[0]), std::fabs(c[1]), std::fabs(c[2])});
    }
    const double diag = box.diagonal();
    // Splitting tightens boxes and speeds clipping; a quadric face is not clipped, and
    // an untrimmed one has no trim cells to refine: its patches stay whole (a sphere's
    // 8 octants instead of 528 sub-patches, a shallower tree to walk).
    const int face = a_.patch_face[p];
    const bool whole = whole_closed_form(face);
    const double bu = m > 1 && du < kMaxSplitDepth && !whole ? bending(net, m, n, true) : 0.0;
    const double bv = n > 1 && dv < kMaxSplitDepth && !whole ? bending(net, m, n, false) : 0.0;
    if (std::max(bu, bv) > kSubPatchFlatness * diag) {
      if (bu >= bv) {
        const double mid = 0.5 * (s0 + s1);
        split_patch(out, p, s0, mid, t0, t1, du + 1, dv, extension);
        split_patch(out, p, mid, s1, t0, t1, du + 1, dv, extension);
      } else {
        const double mid = 0.5 * (t0 + t1);
        split_patch(out, p, s0, s1, t0, mid, du, dv + 1, extension);
        split_patch(out, p, s0, s1, mid, t1, du, dv + 1, extension);
      }
      return;
    }
    // The box grows by the clipping noise so that a hit on its surface is never culled;
    // a closed-form face's by its tolerance as well: its roots are the quadric's, which
    // a net's box holds only to rounding, and at a pole (a cone's apex, where every
    // sub-patch ends) a root a hair past the net is the patch's (nist_ftc_10: 2.5e-11
    // past the boxes of the sub-patch it belongs to, a line through the apex missed).
    const bool closed_form = a_.face_quadric[face].kind != QuadricKind::none;
    const double pad = kRayNoiseFactor * (m + n) * DBL_EPSILON * scale + (closed_form ? a_.face_tolerance[face] : 0.0);
    for (int c = 0; c < 3; ++c) {
      box.lo[c] -= pad;
      box.hi[c] += pad;
    }
    SubPatch sp{p, s0, s1, t0, t1, extension, m, n, int(out.points.size()), scale, box, slab_of(net, m, n, pad)};
    sp.face = face;
    sp.closed_form = closed_form;
    if (extension) {
      // A strip along a patch side, where the trim loops run: a quadtree of cells would
      // split down to its depth limit everywhere (screw.step: 0.64 s instead of 2 ms to
      // build). Its hits are tolerant anyway; each takes the crossing count.
      sp.side = TrimCell::boundary;
    } else if (!classify_trim_cells(sp, out.cells)) {
      return;  // outside its face: no hit to find
    }
    out.points.insert(out.points.end(), net, net + 4 * (m + 1) * (n + 1));
    out.subs.push_back(sp);
  }

  // How far a polished hit's parameter may lie from the clipped region, on a sub-patch
  // of this width in the patch's parameter (candidate_hit).
  static double newton_reach(double width) { return 4 * kRayParamTol * width + kRayNewtonTol; }

  // Bounds (near_u, near_v) of the face tolerance as distances in the face's parameters
  // over the sub-patch (candidate_hit's eps_u, eps_v), infinite where none is known.
  void near_bounds(const SubPatch& sp, double& near_u, double& near_v) const {
    const int p = sp.patch, face = a_.patch_face[p];
    const ParameterMap &mu = a_.u_map[p], &mv = a_.v_map[p];
    const double tol = a_.face_tolerance[face];
    double su_lo = INFINITY, su_hi = 0, sv_lo = INFINITY, sv_hi = 0, eu = 0, ev = 0;
    for (int a = 0; a <= kSpeedSamples; ++a)
      for (int b = 0; b <= kSpeedSamples; ++b) {
        const double s = sp.s0 + (sp.s1 - sp.s0) * a / kSpeedSamples;
        const double t = sp.t0 + (sp.t1 - sp.t0) * b / kSpeedSamples;
        const PatchJet j = patch_jet(patch_net(p), a_.patch_m[p], a_.patch_n[p], s, t);
        const double su = length(j.du), sv = length(j.dv);
        su_lo = std::min(su_lo, su);
        su_hi = std::max(su_hi, su);
        sv_lo = std::min(sv_lo, sv);
        sv_hi = std::max(sv_hi, sv);
        eu = std::max(eu, tol * std::fabs(mu.derivative(s)) / su);
        ev = std::max(ev, tol * std::fabs(mv.derivative(t)) / sv);
      }
    const bool known_u = su_lo > 0 && su_hi <= kSpeedSpread * su_lo && std::isfinite(eu);
    const bool known_v = sv_lo > 0 && sv_hi <= kSpeedSpread * sv_lo && std::isfinite(ev);
    near_u = known_u ? kNearMargin * eu : INFINITY;
    near_v = known_v ? kNearMargin * ev : INFINITY;
  }

  // Classify the sub-patch's cells against its face's trim loops (side, and its tree in
  // `cells`); false if it lies outside the face everywhere, beyond its tolerance.
  bool classify_trim_cells(SubPatch& sp, TrimCells& cells) const {
    const int p = sp.patch, face = a_.patch_face[p];
    if (trims_.face_first[face] == trims_.face_first[face + 1]) return true;  // untrimmed
    TrimCells::Region region{sp.s0, sp.s1, sp.t0, sp.t1,
                             kCellReachPad * newton_reach(sp.s1 - sp.s0),
                             kCellReachPad * newton_reach(sp.t1 - sp.t0),
                             &a_.u_map[p], &a_.v_map[p], 0.0, 0.0};
    near_bounds(sp, region.near_u, region.near_v);
    const TrimCells::Root root = cells.build(trims_, face, region);
    sp.side = root.side;
    sp.cells = root.node;
    return !(root.node < 0 && root.side == TrimCell::outside);
  }

  // The trim cell of the sub-patch holding patch parameters (s, t).
  TrimCell trim_cell(const SubPatch& sp, double s, double t) const {
    if (sp.cells < 0) return sp.side;
    return cells_.at(sp.cells, (s - sp.s0) / (sp.s1 - sp.s0), (t - sp.t0) / (sp.t1 - sp.t0));
  }

  // The slab along the net's normal at its middle (the cross product of its diagonals),
  // padded like the box; unbounded if the diagonals are parallel.
  static Slab slab_of(const double* net, int m, int n, double pad) {
    auto at = [&](int i, int j) {
      const double* q = net + 4 * (i * (n + 1) + j);
      return Vec3{q[0] / q[3], q[1] / q[3], q[2] / q[3]};
    };
    const Vec3 normal = cross(at(m, n) - at(0, 0), at(m, 0) - at(0, n));
    const double len = length(normal);
    if (!(len > 0.0)) return Slab{};
    const Vec3 unit = (1.0 / len) * normal;
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i <= m; ++i)
      for (int j = 0; j <= n; ++j) {
        const double h = dot(unit, at(i, j));
        lo = std::min(lo, h);
        hi = std::max(hi, h);
      }
    return Slab{unit, lo - pad, hi + pad};
  }

  // Visit every accepted hit with t_min < t < limit; visit(hit, limit) may lower the
  // limit (nearest-hit search) and returns true to stop. Extension hits are visited
  // where they stand for a crossing, or all of them without `judge_extensions`.
  // With `only` (a sub-patch, -1 for all) that sub-patch alone is searched.
  template <class Visit>
  void traverse(const Vec3& o, const Vec3& d, double t_min, double limit, int& iterations,
                bool judge_extensions, Visit&& visit, int only = -1, const StartFaces& starts = {}) const {
    if (bvh_.empty()) return;
    const RaySlabs ray{{o.x, o.y, o.z}, {slab_inverse(d.x), slab_inverse(d.y), slab_inverse(d.z)}};
    double enter, leave;
    const bool in_root = ray_box(bvh_.nodes()[0].box, ray.o, ray.inv, t_min, limit, enter, leave);
    // A ray missing the scene's box (a good part of a picture) needs nothing more: the
    // test is made here, inlined into the query, and the walk (a large frame and the
    // registers it saves, 40 instructions before its first test) is not entered.
    if (!in_root && only < 0) return;
    // Compiled twice: the test for whole-face entries in the walk's inner loop cost the
    // rays of scenes without any 5 to 7% of their time (conical-surface.step,
    // red_cube_blue_cylinder.step and abstract_pca.step, one core).
    const RootEntry root{in_root, enter, leave};
    if (group_members_.empty())
      walk<false>(o, d, ray, root, t_min, limit, iterations, judge_extensions, visit, only, starts);
    else
      walk<true>(o, d, ray, root, t_min, limit, iterations, judge_extensions, visit, only, starts);
  }

  // The ray as the slab tests read it: origin, and 1/d by slab_inverse.
  struct RaySlabs {
    double o[3], inv[3];
  };
  // Does the ray meet the root's box within (t_min, limit), and where?
  struct RootEntry {
    bool meets;
    double enter, leave;
  };

  template <bool kEntries, class Visit>
  [[gnu::noinline]] void walk(const Vec3& o, const Vec3& d, const RaySlabs& ray, const RootEntry& root,
                              double t_min, double limit, int& iterations, bool judge_extensions, Visit& visit,
                              int only, const StartFaces& starts) const {
    const double* od = ray.o;
    const double* inv = ray.inv;
    // Nodes wait with the ray's entry into their box: a node is dropped when it is
    // popped after a nearer hit has lowered the limit below that entry. The stack is
    // three arrays, not one of entries: a pushed node is mostly popped at once, and the
    // wide load copying a whole entry cannot be forwarded from the separate stores that
    // wrote its fields (in a profile of a sphere's rays the pop held a sixth of the
    // traversal's samples).
    int wait_node[kTraversalStack];
    double wait_enter[kTraversalStack], wait_leave[kTraversalStack];
    int top = 0;
    auto push = [&](int node, double node_enter, double node_leave) {
      wait_node[top] = node;
      wait_enter[top] = node_enter;
      wait_leave[top] = node_leave;
      ++top;
    };
    const auto& nodes = bvh_.nodes();
    double enter, leave;
    if (root.meets) push(0, root.enter, root.leave);
    // The ray's two planes, for clipping and Newton only: built on the first patch that
    // needs them (rays meeting only quadric faces, or nothing, never do: two square
    // roots and divisions a ray).
    RayPlanes planes;
    bool have_planes = false;
    QuadricRoots roots;  // of the last quadric face met
    const double dd = dot(d, d);
    double origin_scale = 0.0;  // with the planes: clipping's noise band only
    RayCandidate cand[kMaxCandidatesPerPatch];
    // A ray cast from a surface (a line's point toward the eye) starts on the sub-patches
    // of that surface, and clipping them converges on the start before the hit is
    // rejected by t_min: the costliest sub-patches of the ray and the least likely to
    // hold a hit. They wait until the rest of the tree is done, so that a hit found
    // elsewhere (any_hit) or a lowered limit spares them; so do those of the faces the
    // caller says the ray starts on (StartFaces).
    int deferred[kDeferredCapacity];
    int waiting = 0;
    const RayFrom own_from{o, d, starts.own_from};  // for the own face's sub-patches
    // The sub-patches that wait hold the start or lie on a face the ray starts on: where
    // the ray leaves such a face tangent to it (an edge between a wall and a fillet seen
    // along the wall, the fillet's double root at the start), clipping converges only
    // linearly on the start and reached its 200-step cap on a fifth of them in a top
    // view of a 3D-printed part (voron0 Gemini: 5,826 of 27,986, 1.2M of its 2.4M
    // clipping steps), for hits t_min rejects. Regions wholly before t_min are dropped
    // there instead: a region's hull bounds its points' t.
    const RayFrom start_from{o, d, t_min};
    // A whole face's entry (clip_whole_face); true to stop. Inlined: called, its closure
    // of a dozen references was built on every walk, entries or not (revolved_sphere.step:
    // 18 of 1,527 instructions a hit, 19 of 688 a ray that meets its box only).
    auto whole_face = [&](const SubPatch& entry) __attribute__((always_inline)) {
      const bool own = starts.own_from > 0.0 && entry.face == starts.face[0];
      const double t_from = own ? std::max(t_min, starts.own_from) : t_min;
      // The face's roots first, here: a ray through the box that misses the surface (a
      // third of a sphere's picture) does not enter clip_whole_face.
      solve_face(entry.face, o, d, roots, iterations);
      return roots.may_meet(entry.face, t_from, limit) &&
             clip_whole_face(entry, o, d, dd, t_from, limit, roots, iterations, judge_extensions, visit);
    };
    // Clip sub-patch `k` (its ray interval checked by the caller), regions before t_min
    // dropped if `at_start`; true to stop. Inlined at its three calls, for the closure
    // as whole_face's: 12 to 32 instructions a ray fewer on revolved_sphere.step,
    // conical-surface.step, io1-ug-214.stp and red_cube_blue_cylinder.step (callgrind).
    auto clip = [&](int k, bool at_start) __attribute__((always_inline)) {
      const SubPatch& sp = subs_[k];
      if (!sp.closed_form && !have_planes) {
        planes = ray_planes(o, d);
        origin_scale = std::max({std::fabs(o.x), std::fabs(o.y), std::fabs(o.z)});
        have_planes = true;
      }
      const bool own = starts.own_from > 0.0 && sp.face == starts.face[0];
      const RayFrom* from = own ? &own_from : at_start ? &start_from : nullptr;
      const int found = sp.closed_form ? quadric_candidates(sp, o, d, t_min, limit, roots, cand, iterations)
                                       : clip_ray_patch(sub_points_.data() + sp.first, sp.m, sp.n, planes,
                                                        sp.scale + origin_scale, cand,
                                                        kMaxCandidatesPerPatch, iterations, from);
      const double t_from = own ? std::max(t_min, starts.own_from) : t_min;
      for (int c = 0; c < found; ++c) {
        RayHit h;
        if (!candidate_hit(sp, cand[c], planes, o, d, dd, t_from, limit, h, iterations)) continue;
        h.sub = k;
        if ((!h.beyond || !judge_extensions || extension_counts(o, d, h, iterations)) && visit(h, limit))
          return true;
      }
      return false;
    };
    if (only >= 0) {
      const SubPatch& sp = subs_[only];
      if (ray_box(sp.box, od, inv, t_min, limit, enter, leave) && ray_slab(sp.slab, o, d, enter, leave))
        clip(only, enter <= t_min);
      return;
    }
    while (top > 0) {
      --top;
      const int at = wait_node[top];
      const double at_enter = wait_enter[top], at_leave = wait_leave[top];
      if (at_enter > limit) continue;
      const BVHNode& node = nodes[at];
      if (node.count == 0) {
        const int left = at + 1, right = node.first;
        double in[2], out[2];
        const int met = ray_box_pair(nodes[left].box, nodes[right].box, od, inv, t_min, limit, in, out);
        const bool hl = met & 1, hr = met & 2;
        const double el = in[0], er = in[1], ll = out[0], lr = out[1];
        if (top + 2 > kTraversalStack) continue;  // deeper than any balanced tree we build
        if (hl && hr) {
          // The nearer child is popped first.
          if (el <= er) {
            push(right, er, lr);
            push(left, el, ll);
          } else {
            push(left, el, ll);
            push(right, er, lr);
          }
        } else if (hl) {
          push(left, el, ll);
        } else if (hr) {
          push(right, er, lr);
        }
        continue;
      }
      for (int i = node.first; i < node.first + node.count; ++i) {
        const SubPatch& sp = subs_[leaf_order_[i]];
        // A face met in closed form whose roots with the ray are known already, none of
        // them in (t_min, limit), holds no hit in any of its sub-patches: their boxes
        // need no test (a ray through a sphere's box passes most of its octants' boxes).
        if (sp.closed_form && !roots.may_meet(sp.face, t_min, limit)) continue;
        // The sub-patch's own box and slab (a leaf's box bounds all its sub-patches). A
        // leaf of one sub-patch has its box: the ray's interval in it is the one it was
        // pushed with, cut at the limit as it is now (the same numbers ray_box gives).
        if (node.count == 1) {
          enter = at_enter;
          leave = std::min(at_leave, limit);
          if (!(enter <= leave)) continue;
        } else if (!ray_box(sp.box, od, inv, t_min, limit, enter, leave)) {
          continue;
        }
        // (A whole face's entry has no slab: Slab{} holds every point.)
        if (!(kEntries && sp.whole >= 0) && !ray_slab(sp.slab, o, d, enter, leave)) continue;
        const bool at_start = enter <= t_min || starts.holds(sp.face);
        if (at_start && waiting < kDeferredCapacity) {
          deferred[waiting++] = leaf_order_[i];
          continue;
        }
        if (kEntries && sp.whole >= 0 ? whole_face(sp) : clip(leaf_order_[i], at_start)) return;
      }
    }
    for (int w = 0; w < waiting; ++w) {
      const SubPatch& sp = subs_[deferred[w]];
      if (ray_box(sp.box, od, inv, t_min, limit, enter, leave) &&
          (kEntries && sp.whole >= 0 ? whole_face(sp) : clip(deferred[w], true)))
        return;
    }
  }

  // One ray's roots with one face's surface and their face coordinates: a ray visits
  // several sub-patches of a face in a row, and the roots are the face's, not theirs.
  // Their places in one patch's parameters are kept too, for the patch's next sub-patch.
  // Both are found only for roots in the query's range when first asked for (`placed`
  // and `in_patch` are bit sets over the roots): the far root of a ray through a sphere
  // is mostly never placed.
  struct QuadricRoots {
    int face = -1, count = 0;
    double t[kMaxSurfaceRoots];
    bool touch[kMaxSurfaceRoots];
    SurfaceCoordinate u[kMaxSurfaceRoots], v[kMaxSurfaceRoots];
    int patch = -1;
    unsigned placed = 0, in_patch = 0;
    double s[kMaxSurfaceRoots], st[kMaxSurfaceRoots];

    // Does face f's surface meet the ray within (t_min, limit)? Known only for the
    // face solved last; true where unknown.
    bool may_meet(int f, double t_min, double limit) const {
      if (f != face) return true;
      for (int i = 0; i < count; ++i)
        if (t[i] > t_min && t[i] < limit) return true;
      return false;
    }
  };

  // A whole face's entry (group_whole_faces): each root of the ray with the face's
  // surface in (t_from, limit), in the members whose face parameters may hold it
  // (member_window) and then do (the patches holding it: two on a side they share), as
  // traverse's clip takes it in each member's sub-patch; true to stop. For the nearest
  // hit, the first accepted hit lowers the limit below the root, and the other members
  // are not tried. `roots` are the face's already (solve_face, in traverse's whole_face).
  // Out of line: gcc -O3 inlined it into the walk once root_in_region lost its
  // divisions here, and a ray meeting a sphere's box but not the sphere, which never
  // enters it, took 1.8x as long (6.7 against 3.7 ms for 90,466 such rays, one core).
  template <class Visit>
  [[gnu::noinline]] bool clip_whole_face(const SubPatch& entry, const Vec3& o, const Vec3& d, double dd,
                                         double t_from, double& limit, QuadricRoots& roots, int& iterations,
                                         bool judge_extensions, Visit& visit) const {
    const Quadric& surface = a_.face_quadric[entry.face];
    const WholeFace& whole = whole_faces_[entry.whole];
    const ParameterWindow* windows = face_windows_.data() + whole.first_window;
    const std::uint64_t* holds = window_members_.data() + whole.first_window;
    for (int i = 0; i < roots.count; ++i) {
      if (!(roots.t[i] > t_from && roots.t[i] < limit)) continue;
      place_root(surface, o, d, i, roots);
      std::uint64_t in_u = 0, in_v = 0;
      for (int w = 0; w < whole.u_windows; ++w)
        if (windows[w].holds(roots.u[i])) in_u |= holds[w];
      for (int w = whole.u_windows; w < whole.u_windows + whole.v_windows; ++w)
        if (windows[w].holds(roots.v[i])) in_v |= holds[w];
      // The members in order. A hit accepted in one lowers the limit to this root: the
      // others are not tried.
      for (std::uint64_t may = in_u & in_v; may != 0 && roots.t[i] < limit; may &= may - 1) {
        const int k = group_members_[whole.first_member + std::countr_zero(may)];
        const SubPatch& sp = subs_[k];
        // The root's patch parameters, without root_candidate's cache of them: a whole
        // face's members are whole patches, each of them visited once.
        const int p = sp.patch;
        RayCandidate c;
        if (!root_in_region(sp, piece_parameter(a_.u_map[p], roots.u[i]), piece_parameter(a_.v_map[p], roots.v[i]),
                            roots, i, c, true))
          continue;
        // A whole face has no trim loops and its members no extension: candidate_hit
        // would take the closed-form hit at the root's patch parameters (clamped onto
        // the patch), or fall back to the patch's partials. An exact candidate never
        // reads the ray's planes (no Newton steps).
        RayHit h;
        if (!closed_form_hit(p, c.t, std::clamp(c.u, 0.0, 1.0), std::clamp(c.v, 0.0, 1.0), o, d, false, h) &&
            !candidate_hit(sp, c, RayPlanes{}, o, d, dd, t_from, limit, h, iterations))
          continue;
        h.sub = k;
        if ((!h.beyond || !judge_extensions || extension_counts(o, d, h, iterations)) && visit(h, limit))
          return true;
      }
    }
    return false;
  }

  // The roots of the ray with the sub-patch's whole surface (a quadric) whose face
  // parameters fall in the sub-patch's region (its own sides by kSeamSlack: a root on a
  // side shared with a neighbour is found by both, as clipping finds it), as exact
  // candidates. One closed-form solve (per face and ray) counts as one iteration.
  // Roots outside (t_min, limit) are left out: candidate_hit would reject them.
  int quadric_candidates(const SubPatch& sp, const Vec3& o, const Vec3& d, double t_min, double limit,
                         QuadricRoots& roots, RayCandidate* cand, int& iterations) const {
    solve_face(sp.face, o, d, roots, iterations);
    int found = 0;
    for (int i = 0; i < roots.count; ++i)
      if (roots.t[i] > t_min && roots.t[i] < limit && root_candidate(sp, o, d, i, roots, cand[found])) ++found;
    return found;
  }

  // The ray's roots with face f's surface into `roots`, unless they are there already.
  void solve_face(int f, const Vec3& o, const Vec3& d, QuadricRoots& roots, int& iterations) const {
    if (roots.face == f) return;
    ++iterations;
    roots.face = f;
    roots.patch = -1;
    roots.placed = 0;
    roots.count = ray_quadric(a_.face_quadric[f], o, d, roots.t, roots.touch, iterations);
  }

  // Root i's face coordinates, unless known already.
  static void place_root(const Quadric& surface, const Vec3& o, const Vec3& d, int i, QuadricRoots& roots) {
    const unsigned bit = 1u << i;
    if (roots.placed & bit) return;
    quadric_coordinates(surface, o + roots.t[i] * d, roots.u[i], roots.v[i]);
    roots.placed |= bit;
  }

  // Root i as an exact candidate of the sub-patch, if its face parameters fall in the
  // sub-patch's region (see quadric_candidates).
  bool root_candidate(const SubPatch& sp, const Vec3& o, const Vec3& d, int i, QuadricRoots& roots, RayCandidate& cand) const {
    const int p = sp.patch;
    if (roots.patch != p) {
      roots.patch = p;
      roots.in_patch = 0;
    }
    place_root(a_.face_quadric[sp.face], o, d, i, roots);
    const unsigned bit = 1u << i;
    if (!(roots.in_patch & bit)) {
      roots.s[i] = piece_parameter(a_.u_map[p], roots.u[i]);
      roots.st[i] = piece_parameter(a_.v_map[p], roots.v[i]);
      roots.in_patch |= bit;
    }
    return root_in_region(sp, roots.s[i], roots.st[i], roots, i, cand);
  }

  // Root i, at patch parameters (s, t), as an exact candidate of the sub-patch, if it
  // falls in the sub-patch's region (its sides by kSeamSlack, a touch by kTouchSlack and
  // clamped onto them). A sub-patch that is its whole patch (`whole_patch`: a whole
  // face's member) has the patch's parameters as its own: the two divisions by 1 are
  // left out, as they lay on the path of a sphere's hit to its face parameters.
  static bool root_in_region(const SubPatch& sp, double s, double t, const QuadricRoots& roots, int i,
                             RayCandidate& cand, bool whole_patch = false) {
    const double slack = roots.touch[i] ? kTouchSlack : kSeamSlack;
    if (!(s >= sp.s0 - slack && s <= sp.s1 + slack && t >= sp.t0 - slack && t <= sp.t1 + slack)) return false;
    if (roots.touch[i]) {
      s = std::clamp(s, sp.s0, sp.s1);
      t = std::clamp(t, sp.t0, sp.t1);
    }
    cand = whole_patch ? RayCandidate{s, t, true, roots.t[i]}
                       : RayCandidate{(s - sp.s0) / (sp.s1 - sp.s0), (t - sp.t0) / (sp.t1 - sp.t0), true, roots.t[i]};
    return true;
  }

  // A face's quadric stands in for its patches only where they are the same surface in
  // the same parameters: at (kQuadricChecks + 1)^2 points of each patch, the patch point and
  // the quadric's point at the patch's face parameters agree to the face's tolerance
  // (or kQuadricAgreement of their size), and the quadric places the patch point back
  // at its patch parameters. Where they do not (patches moved after import, a frame
  // that is not the patches'), the face is clipped like any other.
  void drop_unfaithful_quadrics() {
    for (int p = 0; p < patch_count(); ++p) {
      Quadric& q = a_.face_quadric[a_.patch_face[p]];
      if (q.kind == QuadricKind::none) continue;
      const ParameterMap &mu = a_.u_map[p], &mv = a_.v_map[p];
      bool faithful = true;
      for (int i = 0; i <= kQuadricChecks && faithful; ++i)
        for (int j = 0; j <= kQuadricChecks && faithful; ++j) {
          const double s = double(i) / kQuadricChecks, t = double(j) / kQuadricChecks;
          const Vec3 x = patch_jet(patch_net(p), a_.patch_m[p], a_.patch_n[p], s, t).p;
          const Vec3 y = quadric_point(q, mu.to_owner(s), mv.to_owner(t));
          const double size = std::max({length(x - q.origin), q.radius, 1.0});
          SurfaceCoordinate u, v;
          quadric_coordinates(q, x, u, v);
          const double back_s = piece_parameter(mu, u);
          const double back_t = piece_parameter(mv, v);
          faithful = length(x - y) <= std::max(a_.face_tolerance[a_.patch_face[p]], kQuadricAgreement * size) &&
                     (std::fabs(back_s - s) <= kQuadricParameterAgreement || at_pole(u, size)) &&
                     std::fabs(back_t - t) <= kQuadricParameterAgreement;
        }
      if (!faithful) q.kind = QuadricKind::none;
    }
  }

  // Per patch, the sign that turns quadric_normal_direction into the patch's own normal
  // orientation (P_s x P_t: the frame's handedness, the parameter maps' directions), or 0
  // where the patch does not agree with its quadric's normal (kQuadricNormalAgreement)
  // or has no quadric: its hits take the patch's partials.
  std::vector<int> quadric_signs() const {
    std::vector<int> out(patch_count(), 0);
    for (int p = 0; p < patch_count(); ++p) {
      const Quadric& q = a_.face_quadric[a_.patch_face[p]];
      if (q.kind == QuadricKind::none) continue;
      int sign = 0;
      bool agrees = true;
      for (int i = 1; i < kQuadricNormalChecks && agrees; ++i)
        for (int k = 1; k < kQuadricNormalChecks && agrees; ++k) {
          const PatchJet j = patch_jet(patch_net(p), a_.patch_m[p], a_.patch_n[p],
                                       double(i) / kQuadricNormalChecks, double(k) / kQuadricNormalChecks);
          const Vec3 n = cross(j.du, j.dv), g = quadric_normal_direction(q, j.p);
          const double ln = length(n), lg = length(g);
          const double cosine = ln > 0.0 && lg > 0.0 ? dot(n, g) / (ln * lg) : 0.0;
          const int here = cosine >= 1.0 - kQuadricNormalAgreement ? 1 : cosine <= kQuadricNormalAgreement - 1.0 ? -1 : 0;
          agrees = here != 0 && (sign == 0 || here == sign);
          sign = here;
        }
      out[p] = agrees ? sign : 0;
    }
    return out;
  }

  // Is the point a pole of the angle u (a sphere's pole, a cone's apex), where every u
  // names it?
  static bool at_pole(const SurfaceCoordinate& u, double size) {
    return u.angle && u.r <= kQuadricAgreement * size;
  }

  static double piece_parameter(const ParameterMap& map, const SurfaceCoordinate& x) {
    return x.angle ? map.to_piece_of_angle(x.c, x.s, x.r) : map.to_piece(x.value);
  }

  // The hit at ray parameter t_hit of a closed-form root on patch p at patch parameters
  // (s, t), off its face's trim loops: the quadric's normal, turned to the patch's
  // orientation, and no patch point at all (a patch jet was a seventh of a sphere's hit
  // time). False where the patch's normal sign is unknown or the quadric's normal
  // vanishes (a cone's apex): the caller takes the patch's partials there.
  bool closed_form_hit(int p, double t_hit, double s, double t, const Vec3& o, const Vec3& d, bool beyond, RayHit& hit) const {
    const int sign = quadric_sign_[p], face = a_.patch_face[p];
    if (sign == 0) return false;
    const Vec3 along = double(sign) * quadric_normal_direction(a_.face_quadric[face], o + t_hit * d);
    const double len = length(along);
    if (!(len > 0.0)) return false;
    hit.tolerant = hit.beyond = beyond;
    hit.t = t_hit;
    hit.face = face;
    hit.patch = p;
    hit.u = a_.u_map[p].to_owner(s);
    hit.v = a_.v_map[p].to_owner(t);
    hit.normal = (a_.face_reversed[face] ? -1.0 : 1.0) / len * along;
    return true;
  }

  // Polish a candidate on the whole patch, place it on the ray, test range and trims.
  bool candidate_hit(const SubPatch& sp, const RayCandidate& c, const RayPlanes& planes, const Vec3& o,
                     const Vec3& d, double dd, double t_min, double t_limit, RayHit& hit,
                     int& iterations) const {
    const int p = sp.patch, m = a_.patch_m[p], n = a_.patch_n[p];
    const double* net = patch_net(p);
    double s = sp.s0 + (sp.s1 - sp.s0) * c.u, t = sp.t0 + (sp.t1 - sp.t0) * c.v;
    // Newton on (n1.X + c1, n2.X + c2) = 0; the clipped region holds one simple root
    // unless the ray grazes the surface, where the region's centre stands. A root on the
    // patch's boundary (a seam) is approached from either side by rounding: Newton may
    // step past the boundary of the searched domain by kSeamSlack: the patch itself for
    // its own sub-patches, its extended domain for the extension's strips.
    const Domain e = sp.extension ? domains_[p] : Domain{};
    double ps = s, pt = t;
    bool converged = c.exact;
    for (int step = 0; step < kRayNewtonSteps && !c.exact; ++step) {
      const PatchJet j = patch_jet(net, m, n, ps, pt);
      const double f1 = dot(planes.n1, j.p) + planes.c1, f2 = dot(planes.n2, j.p) + planes.c2;
      const double a11 = dot(planes.n1, j.du), a12 = dot(planes.n1, j.dv);
      const double a21 = dot(planes.n2, j.du), a22 = dot(planes.n2, j.dv);
      const double det = a11 * a22 - a12 * a21;
      if (det == 0.0 || !std::isfinite(det)) break;
      const double ds = -(f1 * a22 - a12 * f2) / det, dt = -(a11 * f2 - f1 * a21) / det;
      ps += ds;
      pt += dt;
      if (!(ps >= e.s0 - kSeamSlack && ps <= e.s1 + kSeamSlack && pt >= e.t0 - kSeamSlack &&
            pt <= e.t1 + kSeamSlack))
        break;
      if (std::fabs(ds) <= kRayNewtonTol && std::fabs(dt) <= kRayNewtonTol) {
        converged = true;
        break;
      }
    }
    // Newton must stay near the region clipping found (a grazing ray can send it away).
    const double reach_s = newton_reach(sp.s1 - sp.s0), reach_t = newton_reach(sp.t1 - sp.t0);
    // The root is Newton's, or the region's centre where Newton failed or strayed (known
    // then only to the region's size). The point standing for it lies on the searched
    // domain (a clipped region reaches past its sub-patch by the clipping noise, Newton
    // past the domain by kSeamSlack), and on the patch itself unless the root lies past
    // it by more than its uncertainty (then on its extension). The ray's t is the
    // root's; the face parameters and normal the point's.
    const bool polished = converged && std::fabs(ps - s) <= reach_s && std::fabs(pt - t) <= reach_t;
    if (polished) {
      s = ps;
      t = pt;
    }
    const double root_s = s, root_t = t;
    s = std::clamp(s, e.s0, e.s1);
    t = std::clamp(t, e.t0, e.t1);
    // Past a pole (a closed-form face's, see patch_domains) the root is near the pole's
    // one point, which is on the patch: a tolerant hit there, not an extension's.
    double past_sides, past_poles;
    domains_[p].past(s, t, past_sides, past_poles);
    const bool beyond = polished ? past_sides > kSeamSlack
                                 : std::max(-s, s - 1.0) > kRayParamTol * (sp.s1 - sp.s0) ||
                                       std::max(-t, t - 1.0) > kRayParamTol * (sp.t1 - sp.t0);
    const bool past_pole = polished && !beyond && past_poles > kSeamSlack;
    // The patch's own sub-patches have a root on the patch, but not one past its side by
    // less than kSeamSlack (rounding puts a root at the side on either of it, and their
    // boxes, padded by the clipping noise only, may cull it: kicad DB15, a line through
    // an edge 6.5e-13 past a plane patch's side): the extension keeps those, as hits on
    // the patch.
    if (sp.extension && !beyond && std::max(past_sides, past_poles) <= 0.0) return false;
    // A closed-form root's t is known already: out of range, it needs no patch point.
    if (c.exact && !(c.t > t_min && c.t < t_limit)) return false;
    if (!beyond) {
      s = std::clamp(s, 0.0, 1.0);
      t = std::clamp(t, 0.0, 1.0);
    }
    const int face = a_.patch_face[p];
    const ParameterMap &mu = a_.u_map[p], &mv = a_.v_map[p];
    auto accept = [&](double t_hit, double U, double V, TrimSide side, Vec3 normal) {
      const double len = length(normal);
      hit.tolerant = side == TrimSide::near || beyond || past_pole;
      hit.rim = side == TrimSide::rim && !hit.tolerant;
      hit.beyond = beyond;
      hit.t = t_hit;
      hit.face = face;
      hit.patch = p;
      hit.u = U;
      hit.v = V;
      hit.normal = len > 0 ? (a_.face_reversed[face] ? -1.0 : 1.0) / len * normal : normal;
      return true;
    };
    // A closed-form root's trim cell is known before its patch point; off the trim
    // loops, the hit is the quadric's (closed_form_hit).
    TrimCell cell = TrimCell::boundary;
    if (c.exact) {
      cell = trim_cell(sp, s, t);
      if (cell == TrimCell::outside) return false;
      if (cell == TrimCell::inside && closed_form_hit(p, c.t, s, t, o, d, beyond, hit)) return true;
    }
    const PatchJet j = patch_jet(net, m, n, s, t);
    double t_ray = c.t;
    if (!c.exact) {
      const Vec3 root = s == root_s && t == root_t ? j.p : patch_jet(net, m, n, root_s, root_t).p;
      t_ray = dot(root - o, d) / dd;
      if (!(t_ray > t_min && t_ray < t_limit)) return false;
      cell = trim_cell(sp, s, t);
      if (cell == TrimCell::outside) return false;
    }
    const double U = mu.to_owner(s), V = mv.to_owner(t);
    const double speed_u = length(j.du), speed_v = length(j.dv);
    TrimSide side = TrimSide::inside;
    if (cell == TrimCell::boundary) {
      // The face's 3D tolerance as distances in its parameters, through the surface's speed.
      const double tol = a_.face_tolerance[face];
      const double eps_u = speed_u > 0 ? tol * std::fabs(mu.derivative(s)) / speed_u : std::fabs(mu.hi - mu.lo);
      const double eps_v = speed_v > 0 ? tol * std::fabs(mv.derivative(t)) / speed_v : std::fabs(mv.hi - mv.lo);
      // A rim hit is told apart only where its crossing may have been reported before
      // t_min (intersect): its partner lies within both faces' tolerances of it.
      const bool find_rim = (t_ray - t_min) * std::sqrt(dd) <= tol + max_tolerance_;
      side = classify_trim(trims_, face, U, V, eps_u, eps_v, iterations, find_rim);
      if (side == TrimSide::outside) return false;
    }
    Vec3 normal = cross(j.du, j.dv);
    // At a collapsed patch edge one partial vanishes up to rounding, and their cross
    // product points anywhere: take the limit from inside the patch instead.
    if (length(normal) <= kDegenerateNormal * speed_u * speed_v || speed_u <= kDegenerateNormal * speed_v ||
        speed_v <= kDegenerateNormal * speed_u) {
      const double ns = s + (s < 0.5 ? kPoleStep : -kPoleStep);
      const double nt = t + (t < 0.5 ? kPoleStep : -kPoleStep);
      const PatchJet k = patch_jet(net, m, n, ns, nt);
      normal = cross(k.du, k.dv);
    }
    return accept(t_ray, U, V, side, normal);
  }

  SceneArrays a_;
  TrimLoops trims_;
  std::vector<Domain> domains_;
  std::vector<int> quadric_sign_;  // quadric_signs(), per patch
  double max_tolerance_ = 0.0;
  std::vector<ParamBox> segment_boxes_;
  std::vector<SubPatch> subs_;
  int sub_patches_ = 0;             // subs_ before the whole faces' entries
  std::vector<WholeFace> whole_faces_;       // the whole faces' entries (group_whole_faces)
  std::vector<int> group_members_;           // their members
  std::vector<ParameterWindow> face_windows_;  // their members' distinct windows
  std::vector<std::uint64_t> window_members_;  // per window, the members it holds
  std::vector<int> leaf_order_;     // the BVH's primitives in its order, as indices into subs_
  std::vector<double> sub_points_;
  TrimCells cells_;
  BVH bvh_;
  MetaballField balls_;
};

}  // namespace illustrator
