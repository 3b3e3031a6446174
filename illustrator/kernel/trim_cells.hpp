// Trim tests answered ahead of time. Most hits land far from their face's trim loops,
// where the crossing count (trim.hpp) is the same for every point of a neighbourhood: a
// point's winding number changes only across a loop. So a sub-patch's parameter
// rectangle is cut, quadtree-wise, into cells that no trim segment passes through, and
// each such cell takes the winding number of its centre once, at build time: inside, or
// outside (and, when no segment comes within the face's tolerance of it either, outside
// for certain: a sub-patch all of whose cells are is never clipped at all). Only hits in
// the boundary cells left at the tree's depth limit pay for the crossing count.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <vector>

#include "bernstein.hpp"
#include "parameter_map.hpp"
#include "trim.hpp"

namespace illustrator {

enum class TrimCell : std::uint8_t { inside, outside, boundary };

// Quadtree levels below a sub-patch (cells down to 1/64 of its side): a loop's boundary
// cells then cover a small part of the sub-patches it crosses, at some hundred nodes
// per loop.
constexpr int kTrimTreeDepth = 6;

// Splits of one trim segment in the search for the cells it passes through: a quarter
// circle's box covers the whole quadrant, its pieces' boxes hug the arc. A piece whose
// box meets a block smaller than this fraction of its own size is split again.
constexpr int kMaxPieceSplits = 16;
constexpr double kPieceToBlock = 0.5;

// Piece boxes grow by this fraction of their coordinates' magnitude: de Casteljau's
// rounding, so that the pieces' control points still hold the curve.
constexpr double kPieceRound = 1e-12;

// A cell's face parameters grow by this fraction of their magnitude: the rounding of
// the parameter maps' tan, atan and log is a few ulps.
constexpr double kCellOwnerPad = 1e-12;

// An axis-aligned rectangle of a face's parameter space.
struct ParamBox {
  double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;

  bool meets(const ParamBox& b) const { return u0 <= b.u1 && b.u0 <= u1 && v0 <= b.v1 && b.v0 <= v1; }
  ParamBox grown(double du, double dv) const { return {u0 - du, u1 + du, v0 - dv, v1 + dv}; }
  double size() const { return std::max(u1 - u0, v1 - v0); }
};

// The box of a trim curve's control points (w u, w v, w), which holds the curve where
// the weights are positive; the whole plane where one is not.
inline ParamBox segment_box(const double* p, int degree) {
  ParamBox b;
  for (int k = 0; k <= degree; ++k) {
    const double w = p[3 * k + 2];
    if (!(w > 0.0)) return {-INFINITY, INFINITY, -INFINITY, INFINITY};
    const double u = p[3 * k] / w, v = p[3 * k + 1] / w;
    b = {std::min(b.u0, u), std::max(b.u1, u), std::min(b.v0, v), std::max(b.v1, v)};
  }
  const double round =
      kPieceRound * std::max({std::fabs(b.u0), std::fabs(b.u1), std::fabs(b.v0), std::fabs(b.v1)});
  return b.grown(round, round);
}

// The trim cells of all sub-patches, one quadtree each in a shared node array. A node
// is a TrimCell, or (kSplit) the index of its four children, ordered (s low, t low),
// (s low, t high), (s high, t low), (s high, t high).
class TrimCells {
 public:
  // The part of a sub-patch the tree classifies: patch parameters [s0, s1] x [t0, t1]
  // padded by (pad_s, pad_t) (hits' parameters stray that far from the clipped
  // regions), mapped to the face's parameters by (u_map, v_map); (near_u, near_v)
  // bound the face's tolerance there as parameter distances (classify_trim's eps),
  // infinite where no bound is known.
  struct Region {
    double s0, s1, t0, t1, pad_s, pad_t;
    const ParameterMap *u_map, *v_map;
    double near_u, near_v;
  };

  // Builds the region's tree against face `face`'s loops. Returns its root: a TrimCell
  // if all of the region is one (no tree stored), else a node index.
  struct Root {
    TrimCell side;
    int node;  // -1 if `side` holds for all of the region
  };
  Root build(const TrimLoops& trims, const std::vector<ParamBox>& segment_boxes, int face,
             const Region& region) {
    Builder b{*this, trims, face, region};
    const ParamBox all = b.box(0.0, 1.0, 0.0, 1.0).grown(region.near_u, region.near_v);
    std::vector<int> pieces;
    const int l0 = trims.face_first[face], l1 = trims.face_first[face + 1];
    for (int k = trims.loop_first[l0]; k < trims.loop_first[l1]; ++k)
      if (segment_boxes[k].meets(all))
        pieces.push_back(b.add_piece(trims.points + 3 * trims.seg_first[k], trims.seg_degree[k], 0));
    const std::uint32_t root = b.block(0.0, 1.0, 0.0, 1.0, 0, pieces);
    if ((root & 3) != kSplit) return {TrimCell(root & 3), -1};
    nodes_.push_back(root);
    return {TrimCell::boundary, int(nodes_.size()) - 1};
  }

  // The cell holding (x, y), the point's place in its tree's region ([0, 1]^2).
  TrimCell at(int root, double x, double y) const {
    x = std::clamp(x, 0.0, kBelowOne);
    y = std::clamp(y, 0.0, kBelowOne);
    std::uint32_t node = nodes_[root];
    while ((node & 3) == kSplit) {
      x *= 2;
      y *= 2;
      const int qx = x >= 1.0, qy = y >= 1.0;
      x -= qx;
      y -= qy;
      node = nodes_[(node >> 2) + 2 * qx + qy];
    }
    return TrimCell(node & 3);
  }

 private:
  static constexpr std::uint32_t kSplit = 3;
  static constexpr double kBelowOne = 1.0 - DBL_EPSILON / 2;

  // One tree's construction: the trim pieces met so far and their control points.
  struct Builder {
    TrimCells& cells;
    const TrimLoops& trims;
    int face;
    const Region& region;
    struct Piece {
      int first, degree, splits;  // control points at points[first], 3 per point
      ParamBox box;
    };
    std::vector<Piece> pieces{};
    std::vector<double> points{};

    int add_piece(const double* p, int degree, int splits) {
      const int first = int(points.size());
      points.insert(points.end(), p, p + 3 * (degree + 1));
      pieces.push_back({first, degree, splits, segment_box(p, degree)});
      return int(pieces.size()) - 1;
    }

    // Face parameters of [x0, x1] x [y0, y1] of the region, padded.
    ParamBox box(double x0, double x1, double y0, double y1) const {
      auto range = [](const ParameterMap& map, double a0, double a1, double pad, double& lo, double& hi) {
        const double a = std::max(0.0, a0 - pad), b = std::min(1.0, a1 + pad);
        const double ua = map.to_owner(a), ub = map.to_owner(b);
        const double round = kCellOwnerPad * (std::fabs(ua) + std::fabs(ub) + std::fabs(map.hi - map.lo));
        lo = std::min(ua, ub) - round;
        hi = std::max(ua, ub) + round;
      };
      const Region& g = region;
      ParamBox r;
      range(*g.u_map, g.s0 + (g.s1 - g.s0) * x0, g.s0 + (g.s1 - g.s0) * x1, g.pad_s, r.u0, r.u1);
      range(*g.v_map, g.t0 + (g.t1 - g.t0) * y0, g.t0 + (g.t1 - g.t0) * y1, g.pad_t, r.v0, r.v1);
      return r;
    }

    // Sort a piece into those that may meet the block (crossing) and those that may
    // only come within the tolerance of it (close); split it while its box is large
    // next to the block's.
    void sift(int k, const ParamBox& r, const ParamBox& reach, std::vector<int>& crossing,
              std::vector<int>& close) {
      const Piece piece = pieces[k];
      if (!piece.box.meets(reach)) return;
      if (!piece.box.meets(r)) {
        close.push_back(k);
        return;
      }
      const double size = piece.box.size();
      if (piece.splits >= kMaxPieceSplits || !(kPieceToBlock * size > r.size()) || !std::isfinite(size)) {
        crossing.push_back(k);
        return;
      }
      double coords[3][kMaxDegree + 1], halves[2][3][kMaxDegree + 1];
      for (int c = 0; c < 3; ++c)
        for (int i = 0; i <= piece.degree; ++i) coords[c][i] = points[piece.first + 3 * i + c];
      for (int c = 0; c < 3; ++c) bernstein_split(coords[c], piece.degree, 0.5, halves[0][c], halves[1][c]);
      for (const auto& half : halves) {
        double p[3 * (kMaxDegree + 1)];
        for (int i = 0; i <= piece.degree; ++i)
          for (int c = 0; c < 3; ++c) p[3 * i + c] = half[c][i];
        sift(add_piece(p, piece.degree, piece.splits + 1), r, reach, crossing, close);
      }
    }

    // The node of block [x0, x1] x [y0, y1] at depth `depth`, against the pieces that
    // may come near it: one winding number if no piece meets it, else four quarters.
    std::uint32_t block(double x0, double x1, double y0, double y1, int depth,
                        const std::vector<int>& candidates) {
      const ParamBox r = box(x0, x1, y0, y1);
      const ParamBox reach = r.grown(region.near_u, region.near_v);
      std::vector<int> crossing, close;
      for (int k : candidates) sift(k, r, reach, crossing, close);
      if (crossing.empty()) {
        int iterations = 0;
        const bool in = classify_trim(trims, face, 0.5 * (r.u0 + r.u1), 0.5 * (r.v0 + r.v1), 0.0,
                                      0.0, iterations) == TrimSide::inside;
        return std::uint32_t(in ? TrimCell::inside : close.empty() ? TrimCell::outside : TrimCell::boundary);
      }
      if (depth == kTrimTreeDepth) return std::uint32_t(TrimCell::boundary);
      crossing.insert(crossing.end(), close.begin(), close.end());
      const double xm = 0.5 * (x0 + x1), ym = 0.5 * (y0 + y1);
      const std::uint32_t q[4] = {block(x0, xm, y0, ym, depth + 1, crossing),
                                  block(x0, xm, ym, y1, depth + 1, crossing),
                                  block(xm, x1, y0, ym, depth + 1, crossing),
                                  block(xm, x1, ym, y1, depth + 1, crossing)};
      if (q[0] == q[1] && q[1] == q[2] && q[2] == q[3] && (q[0] & 3) != kSplit) return q[0];
      const std::uint32_t first = std::uint32_t(cells.nodes_.size());
      cells.nodes_.insert(cells.nodes_.end(), q, q + 4);
      return first << 2 | kSplit;
    }
  };

  std::vector<std::uint32_t> nodes_;
};

}  // namespace illustrator
