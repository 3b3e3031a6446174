// Pairs of axis-aligned 2D boxes that meet within a margin: sort by the left side, sweep
// each box against the boxes starting before its right side (plus the margin) ends.
// The drawing's broad phase: which projected lines may cross.
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace illustrator {

struct LineBox {
  double x0, y0, x1, y1;
};

// Index pairs (i, j), i != j, of boxes meeting within margin; each pair once, with i the
// box of smaller left side (ties by index).
inline void overlapping_box_pairs(const std::vector<LineBox>& boxes, double margin,
                                  std::vector<std::int64_t>& out) {
  out.clear();
  std::vector<std::int64_t> order(boxes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::int64_t a, std::int64_t b) { return boxes[a].x0 < boxes[b].x0; });
  for (std::size_t k = 0; k < order.size(); ++k) {
    const LineBox& a = boxes[order[k]];
    for (std::size_t j = k + 1; j < order.size(); ++j) {
      const LineBox& b = boxes[order[j]];
      if (b.x0 > a.x1 + margin) break;
      if (b.y0 <= a.y1 + margin && b.y1 >= a.y0 - margin) {
        out.push_back(order[k]);
        out.push_back(order[j]);
      }
    }
  }
}

}  // namespace illustrator
