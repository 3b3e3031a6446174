// A uniform grid over the segments of 2D polylines, answering "does any segment pass
// within r of this point?". A cell holds stretches of consecutive segments of one
// polyline that pass through it (a finely flattened arc is one stretch, not sixteen
// segments), and a stretch is stored in every cell its segments cross, not every cell
// of its box (a long diagonal line would fill a square of cells). A query reads the
// cells its disc's box meets and measures the segments of their stretches in place, in
// the caller's point array.
//
// Every polyline the grid will hold is given at build time, with a flag saying whether
// it counts yet: lines that join later (hidden pieces kept one by one) are switched on,
// never inserted, so growing and querying allocate nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "bezier_curve.hpp"

namespace illustrator {

// Cells per segment, about one: lines fill a small share of the drawing's box, so the
// cells along them hold a few stretches each. Finer cells make long lines cross more
// of them (4 per segment built the grid of 11752.stp's hidden lines 2x slower), coarser
// ones crowd the cells (1/4 per segment queried 1.3x slower).
constexpr double kCellsPerSegment = 1.0;

// Cells along a side at most: bounds the cell table for a drawing with a few very
// dense spots, where a finer grid would help only there.
constexpr double kMaxCellsPerSide = 4096.0;

// Cells are at least this many query radii wide, so the box of a query disc meets at
// most 2 x 2 cells.
constexpr double kMinCellInRadii = 2.0;

// A segment is stored in the cells it passes within this fraction of a cell of: the
// row-by-row crossing is computed in floating point, and a segment running along a cell
// side must land in the cells on both sides of it.
constexpr double kCellPad = 1e-6;

// Stretches are skipped when the query lies farther than r (1 + kBoxSlack) from their
// box along x or y: the slack keeps the rounding of that test from skipping a segment
// within r.
constexpr double kBoxSlack = 1e-9;

class SegmentGrid {
 public:
  // Polyline k is points offsets[k] .. offsets[k + 1] - 1 of xy (x, y rows), which must
  // outlive the grid; queries reach at most `reach`. All polylines count from the start
  // if `active`.
  SegmentGrid(const double* xy, const std::int64_t* offsets, std::size_t polylines, double reach,
              bool active)
      : xy_(xy), active_(polylines, active ? 1 : 0) {
    size_grid(offsets, polylines, reach);
    std::vector<std::int64_t> next(cell_count() + 1, 0);
    for_each_stretch(offsets, polylines, [&](std::size_t cell, const Stretch&) { ++next[cell + 1]; });
    for (std::size_t c = 0; c < cell_count(); ++c) next[c + 1] += next[c];
    cell_first_ = next;
    stretches_.resize(std::size_t(next.back()));
    for_each_stretch(offsets, polylines,
                     [&](std::size_t cell, const Stretch& s) { stretches_[std::size_t(next[cell]++)] = s; });
  }

  void activate(std::size_t polyline) { active_[polyline] = 1; }

  // Whether an active segment passes within r (<= the build's reach) of q, measured as
  // segment_distance does.
  bool near(Point2 q, double r) const {
    if (stretches_.empty()) return false;
    const int i0 = column(q.x - r), i1 = column(q.x + r), j0 = row(q.y - r), j1 = row(q.y + r);
    const double skip = r * (1.0 + kBoxSlack);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const std::size_t c = std::size_t(j) * std::size_t(nx_) + std::size_t(i);
        for (std::int64_t k = cell_first_[c]; k < cell_first_[c + 1]; ++k) {
          const Stretch& s = stretches_[std::size_t(k)];
          if (!active_[std::size_t(s.polyline)] || s.far(q, skip)) continue;
          for (std::int32_t p = s.first; p < s.last; ++p)
            if (segment_distance(q, point(p), point(p + 1)) <= r) return true;
        }
      }
    return false;
  }

 private:
  // Segments first .. last - 1 (points first .. last) of one polyline, points indexed
  // in 32 bits (the binding checks the count), and their box: a query farther than r
  // from it along x or y skips them unmeasured.
  struct Stretch {
    std::int32_t polyline = 0, first = 0, last = 0;
    Point2 lo, hi;

    Stretch() = default;
    Stretch(std::int32_t polyline_, std::int32_t p, Point2 a, Point2 b)
        : polyline(polyline_), first(p), last(p + 1), lo{std::min(a.x, b.x), std::min(a.y, b.y)},
          hi{std::max(a.x, b.x), std::max(a.y, b.y)} {}
    void grow(Point2 b) {
      lo = {std::min(lo.x, b.x), std::min(lo.y, b.y)};
      hi = {std::max(hi.x, b.x), std::max(hi.y, b.y)};
    }
    bool far(Point2 q, double r) const { return q.x < lo.x - r || q.x > hi.x + r || q.y < lo.y - r || q.y > hi.y + r; }
  };

  Point2 point(std::int64_t p) const { return {xy_[2 * p], xy_[2 * p + 1]}; }
  std::size_t cell_count() const { return std::size_t(nx_) * std::size_t(ny_); }

  // Cell column / row of a coordinate, clamped to the grid (points outside it query its
  // border cells, which hold every segment near them). The clamped value is not
  // negative, so truncation is the floor.
  int column(double x) const { return int(std::clamp((x - x0_) * inverse_cell_, 0.0, double(nx_ - 1))); }
  int row(double y) const { return int(std::clamp((y - y0_) * inverse_cell_, 0.0, double(ny_ - 1))); }

  void size_grid(const std::int64_t* offsets, std::size_t polylines, double reach) {
    const std::int64_t points = offsets[polylines];
    double x1 = -INFINITY, y1 = -INFINITY;
    x0_ = y0_ = INFINITY;
    for (std::int64_t p = 0; p < points; ++p) {
      x0_ = std::min(x0_, xy_[2 * p]);
      x1 = std::max(x1, xy_[2 * p]);
      y0_ = std::min(y0_, xy_[2 * p + 1]);
      y1 = std::max(y1, xy_[2 * p + 1]);
    }
    if (points == 0) x0_ = y0_ = x1 = y1 = 0.0;
    const double w = x1 - x0_, h = y1 - y0_;
    const double cells = kCellsPerSegment * std::max(1.0, double(points) - double(polylines));
    cell_ = std::max({kMinCellInRadii * reach, std::sqrt(w * h / cells), std::max(w, h) / cells,
                      std::max(w, h) / kMaxCellsPerSide});
    inverse_cell_ = 1.0 / cell_;
    nx_ = int(std::floor(w / cell_)) + 1;
    ny_ = int(std::floor(h / cell_)) + 1;
  }

  // Calls visit(cell, stretch) for the cells each polyline's segments pass within the
  // pad of. Consecutive segments inside one cell make one stretch; a segment that
  // crosses cells is a stretch of its own in each of them, found row by row: the columns
  // between its x extremes inside that row's slab.
  template <class Visit>
  void for_each_stretch(const std::int64_t* offsets, std::size_t polylines, Visit&& visit) const {
    const double pad = kCellPad * cell_;
    for (std::size_t k = 0; k < polylines; ++k) {
      Stretch run;
      std::size_t run_cell = 0;
      bool running = false;
      for (std::int64_t p = offsets[k]; p + 1 < offsets[k + 1]; ++p) {
        const Point2 a = point(p), b = point(p + 1);
        const int i0 = column(std::min(a.x, b.x) - pad), i1 = column(std::max(a.x, b.x) + pad);
        const int j0 = row(std::min(a.y, b.y) - pad), j1 = row(std::max(a.y, b.y) + pad);
        const std::size_t cell = std::size_t(j0) * std::size_t(nx_) + std::size_t(i0);
        if (i0 == i1 && j0 == j1 && running && run_cell == cell) {
          run.last = std::int32_t(p + 1);
          run.grow(b);
          continue;
        }
        if (running) visit(run_cell, run);
        running = i0 == i1 && j0 == j1;
        if (running) {
          run = Stretch(std::int32_t(k), std::int32_t(p), a, b);
          run_cell = cell;
          continue;
        }
        const Stretch one(std::int32_t(k), std::int32_t(p), a, b);
        const Point2 ab = b - a;
        for (int j = j0; j <= j1; ++j) {
          double lo = std::min(a.x, b.x), hi = std::max(a.x, b.x);
          if (j0 < j1 && ab.y != 0.0) {
            // The part of the segment with y in the row's slab (grown by the pad).
            const double slab0 = y0_ + j * cell_ - pad, slab1 = y0_ + (j + 1) * cell_ + pad;
            const double t0 = std::clamp((slab0 - a.y) / ab.y, 0.0, 1.0);
            const double t1 = std::clamp((slab1 - a.y) / ab.y, 0.0, 1.0);
            lo = std::min(a.x + t0 * ab.x, a.x + t1 * ab.x);
            hi = std::max(a.x + t0 * ab.x, a.x + t1 * ab.x);
          }
          const int c0 = column(lo - pad), c1 = column(hi + pad);
          for (int i = c0; i <= c1; ++i) visit(std::size_t(j) * std::size_t(nx_) + std::size_t(i), one);
        }
      }
      if (running) visit(run_cell, run);
    }
  }

  const double* xy_;
  double x0_ = 0.0, y0_ = 0.0, cell_ = 1.0, inverse_cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::int64_t> cell_first_;
  std::vector<Stretch> stretches_;
  std::vector<std::uint8_t> active_;
};

}  // namespace illustrator
