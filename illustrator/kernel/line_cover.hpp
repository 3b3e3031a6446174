// Hidden pieces lying under other lines of the drawing (illustrator/line_cover.py): a
// piece is covered when every one of its sample points lies within `cover` of a
// visible line or of a hidden piece kept before it. Pieces come in runs, longest first;
// the pieces of one run are tested together against the lines kept before the run, and
// those not covered join the lines after it.
//
// Whether a sample lies near the visible lines does not depend on the order, so that is
// asked first, on all cores, up to each piece's first sample away from them; the greedy
// pass asks the hidden lines kept so far about the samples the visible lines left open
// (and the visible lines about any samples left after those).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "parallel.hpp"
#include "segment_grid.hpp"

namespace illustrator {

struct CoverPieces {
  const double* samples;        // (pieces, per_piece, 2), in processing order
  std::size_t pieces;
  std::size_t per_piece;
  const std::int64_t* run_first;  // runs + 1 offsets into the pieces
  std::size_t runs;
};

// covered[i] = 1 where piece i is covered. `visible` holds the visible lines, all
// active; `hidden` holds every piece's own polyline (polyline i for piece i), inactive:
// the pass switches on those it keeps.
inline void cover_pieces(const CoverPieces& in, const SegmentGrid& visible, SegmentGrid& hidden,
                         double cover, std::uint8_t* covered) {
  enum : std::uint8_t { unknown, near_visible, open };
  const std::size_t m = in.per_piece;
  auto sample = [&](std::size_t piece, std::size_t k) {
    const double* q = in.samples + 2 * (piece * m + k);
    return Point2{q[0], q[1]};
  };
  // The middle sample first: most pieces are not under other lines, and one sample
  // shows it.
  auto order = [&](std::size_t k) { return k == 0 ? m / 2 : (k <= m / 2 ? k - 1 : k); };
  std::vector<std::uint8_t> state(in.pieces * m, unknown);
  parallel_for(in.pieces, [&](std::size_t i) {
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t s = order(k);
      state[i * m + s] = visible.near(sample(i, s), cover) ? near_visible : open;
      if (state[i * m + s] == open) return;
    }
  });
  for (std::size_t r = 0; r < in.runs; ++r) {
    const std::size_t begin = std::size_t(in.run_first[r]), end = std::size_t(in.run_first[r + 1]);
    for (std::size_t i = begin; i < end; ++i) {
      bool all = true;
      for (std::size_t k = 0; k < m && all; ++k) {
        const std::size_t s = order(k);
        const Point2 q = sample(i, s);
        const bool by_visible = state[i * m + s] == unknown ? visible.near(q, cover)
                                                             : state[i * m + s] == near_visible;
        all = by_visible || hidden.near(q, cover);
      }
      covered[i] = all ? 1 : 0;
    }
    for (std::size_t i = begin; i < end; ++i)
      if (!covered[i]) hidden.activate(i);
  }
}

}  // namespace illustrator
