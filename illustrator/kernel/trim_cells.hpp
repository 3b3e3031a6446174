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

// A cell's face parameters grow by this fraction of their magnitude: the rounding of
// the parameter maps' tan, atan and log is a few ulps.
constexpr double kCellOwnerPad = 1e-12;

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
  Root build(const TrimLoops& trims, int face, const Region& region) {
    Builder b{*this, trims, face, region};
    const ParamBox all = b.box(0, 0, kCellsPerSide).grown(region.near_u, region.near_v);
    std::vector<int> pieces;
    const int l0 = trims.face_first[face], l1 = trims.face_first[face + 1];
    for (int k = trims.loop_first[l0]; k < trims.loop_first[l1]; ++k)
      if (trims.boxes[k].meets(all))
        pieces.push_back(b.add_piece(trims.points + 3 * trims.seg_first[k], trims.seg_degree[k], 0));
    b.blocks.resize(1);
    b.block(0, 0, 0, kCellsPerSide, pieces);
    b.wind();
    const std::uint32_t root = b.emit(0);
    if ((root & 3) != kSplit) return {TrimCell(root & 3), -1};
    nodes_.push_back(root);
    return {TrimCell::boundary, int(nodes_.size()) - 1};
  }

  // Moves the trees of `other` (built apart, on another thread) to the end of this
  // store; returns the offset to add to their roots.
  int append(const TrimCells& other) {
    const std::uint32_t offset = std::uint32_t(nodes_.size());
    for (const std::uint32_t node : other.nodes_)
      nodes_.push_back((node & 3) == kSplit ? (((node >> 2) + offset) << 2) | kSplit : node);
    return int(offset);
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

  static constexpr int kCellsPerSide = 1 << kTrimTreeDepth;

  // One tree's construction. The blocks are squares of the finest cells (i along s, j
  // along t). Those no trim piece meets are "clear": the winding number is the same on
  // all of one, and on clear blocks that touch, whose union is a connected region no
  // loop crosses; so it is computed once per connected set of clear blocks.
  struct Builder {
    TrimCells& cells;
    const TrimLoops& trims;
    int face;
    const Region& region;
    struct Piece {
      int first, degree, splits;  // control points at points[first], 3 per point
      ParamBox box;
    };
    struct Block {
      int i, j, size;
      int quarters;  // first of its four quarters in blocks, or -1 for a leaf
      bool clear;    // no piece meets it
      bool close;    // some piece comes within the tolerance of it
      int set;       // union-find parent among the clear leaves
      bool inside;   // winding number nonzero (clear leaves, once wound)
    };
    std::vector<Piece> pieces{};
    std::vector<double> points{};
    std::vector<Block> blocks{};

    int add_piece(const double* p, int degree, int splits) {
      const int first = int(points.size());
      points.insert(points.end(), p, p + 3 * (degree + 1));
      pieces.push_back({first, degree, splits, segment_box(p, degree)});
      return int(pieces.size()) - 1;
    }

    // Face parameters of the block of `size` cells at (i, j), padded.
    ParamBox box(int i, int j, int size) const {
      auto range = [](const ParameterMap& map, double x0, double x1, int k0, int k1, double pad,
                      double& lo, double& hi) {
        const double a = std::max(0.0, x0 + (x1 - x0) * k0 / kCellsPerSide - pad);
        const double b = std::min(1.0, x0 + (x1 - x0) * k1 / kCellsPerSide + pad);
        const double ua = map.to_owner(a), ub = map.to_owner(b);
        const double round = kCellOwnerPad * (std::fabs(ua) + std::fabs(ub) + std::fabs(map.hi - map.lo));
        lo = std::min(ua, ub) - round;
        hi = std::max(ua, ub) + round;
      };
      const Region& g = region;
      ParamBox r;
      range(*g.u_map, g.s0, g.s1, i, i + size, g.pad_s, r.u0, r.u1);
      range(*g.v_map, g.t0, g.t1, j, j + size, g.pad_t, r.v0, r.v1);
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
      double coords[3][kMaxDegree + 1] = {}, halves[2][3][kMaxDegree + 1] = {};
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

    // Fill blocks[index] with the block at (i, j), against the pieces that may come
    // near it, and its quarters below it.
    void block(int index, int i, int j, int size, const std::vector<int>& candidates) {
      const ParamBox r = box(i, j, size);
      const ParamBox reach = r.grown(region.near_u, region.near_v);
      std::vector<int> crossing, close;
      for (int k : candidates) sift(k, r, reach, crossing, close);
      blocks[index] = {i, j, size, -1, crossing.empty(), !close.empty(), index, false};
      if (crossing.empty() || size == 1) return;
      crossing.insert(crossing.end(), close.begin(), close.end());
      const int half = size / 2, first = int(blocks.size());
      blocks.resize(first + 4);
      blocks[index].quarters = first;
      block(first, i, j, half, crossing);
      block(first + 1, i, j + half, half, crossing);
      block(first + 2, i + half, j, half, crossing);
      block(first + 3, i + half, j + half, half, crossing);
    }

    int find(int b) {
      while (blocks[b].set != b) b = blocks[b].set = blocks[blocks[b].set].set;
      return b;
    }

    // The winding number of every clear leaf: one classify_trim per connected set.
    void wind() {
      std::vector<int> owner(kCellsPerSide * kCellsPerSide, -1);
      for (int b = 0; b < int(blocks.size()); ++b) {
        const Block& k = blocks[b];
        if (k.quarters >= 0 || !k.clear) continue;
        for (int i = k.i; i < k.i + k.size; ++i)
          for (int j = k.j; j < k.j + k.size; ++j) owner[i * kCellsPerSide + j] = b;
      }
      auto join = [&](int a, int b) {
        if (a < 0 || b < 0) return;
        a = find(a);
        b = find(b);
        if (a != b) blocks[b].set = a;
      };
      // Each clear leaf with the clear leaves along its high-s and high-t sides.
      for (int b = 0; b < int(blocks.size()); ++b) {
        const Block& k = blocks[b];
        if (k.quarters >= 0 || !k.clear) continue;
        for (int e = 0; e < k.size; ++e) {
          if (k.i + k.size < kCellsPerSide) join(b, owner[(k.i + k.size) * kCellsPerSide + k.j + e]);
          if (k.j + k.size < kCellsPerSide) join(b, owner[(k.i + e) * kCellsPerSide + k.j + k.size]);
        }
      }
      std::vector<std::int8_t> inside(blocks.size(), -1);
      for (int b = 0; b < int(blocks.size()); ++b) {
        Block& k = blocks[b];
        if (k.quarters >= 0 || !k.clear) continue;
        const int root = find(b);
        if (inside[root] < 0) {
          const Block& rep = blocks[root];
          const ParamBox r = box(rep.i, rep.j, rep.size);
          int iterations = 0;
          inside[root] = classify_trim(trims, face, 0.5 * (r.u0 + r.u1), 0.5 * (r.v0 + r.v1), 0.0,
                                       0.0, iterations) == TrimSide::inside;
        }
        k.inside = inside[root] == 1;
      }
    }

    // The node of block b, its equal quarters merged.
    std::uint32_t emit(int b) {
      const Block& k = blocks[b];
      if (k.quarters < 0) {
        const TrimCell side = !k.clear ? TrimCell::boundary
                              : k.inside ? TrimCell::inside
                              : k.close  ? TrimCell::boundary
                                         : TrimCell::outside;
        return std::uint32_t(side);
      }
      std::uint32_t q[4];
      for (int i = 0; i < 4; ++i) q[i] = emit(k.quarters + i);
      if (q[0] == q[1] && q[1] == q[2] && q[2] == q[3] && (q[0] & 3) != kSplit) return q[0];
      const std::uint32_t first = std::uint32_t(cells.nodes_.size());
      cells.nodes_.insert(cells.nodes_.end(), q, q + 4);
      return first << 2 | kSplit;
    }
  };

  std::vector<std::uint32_t> nodes_;
};

}  // namespace illustrator
