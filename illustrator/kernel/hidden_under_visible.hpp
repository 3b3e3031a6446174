// Hidden pieces lying on visible ones where the curve intersector found two lines
// overlapping (illustrator/hlr.py, drop_hidden_under_visible): such a piece is the same
// line of the drawing as the visible piece it lies on, drawn once, as visible.
//
// An overlap maps a stretch [a0, a1] of one line monotonically onto [b0, b1] of
// another. A hidden piece of the first line whose middle lies in the stretch (within
// `slack`, the split merging distance, of its ends) is under a visible piece of the
// other if that one holds the middle's image, mapped linearly: the map is not linear,
// but that decides containment except within rounding of the overlap's ends. Each
// overlap is taken from both of its lines.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace illustrator {

struct LinePiece {
  std::int64_t line;
  double s0, s1;
  bool visible;
};

struct LineOverlap {
  std::int64_t line;
  double a0, a1;
  std::int64_t other;
  double b0, b1;
};

// Which pieces are hidden ones under a visible piece (true to drop).
inline std::vector<std::uint8_t> hidden_under_visible(const std::vector<LinePiece>& pieces,
                                                      const std::vector<LineOverlap>& overlaps,
                                                      double slack) {
  const std::size_t n = pieces.size();
  std::vector<std::uint8_t> drop(n, 0);
  std::vector<double> middles(n);
  for (std::size_t k = 0; k < n; ++k) middles[k] = 0.5 * (pieces[k].s0 + pieces[k].s1);
  auto middle = [&](std::size_t k) { return middles[k]; };
  // Hidden pieces by (line, middle) and visible ones by (line, s0): within a line the
  // visible pieces do not overlap, so the last one starting at or before a parameter is
  // the only one that can hold it.
  std::vector<std::size_t> hidden, visible;
  for (std::size_t k = 0; k < n; ++k) (pieces[k].visible ? visible : hidden).push_back(k);
  if (hidden.empty() || overlaps.empty()) return drop;
  std::sort(hidden.begin(), hidden.end(), [&](std::size_t i, std::size_t j) {
    return pieces[i].line != pieces[j].line ? pieces[i].line < pieces[j].line : middle(i) < middle(j);
  });
  std::sort(visible.begin(), visible.end(), [&](std::size_t i, std::size_t j) {
    return pieces[i].line != pieces[j].line ? pieces[i].line < pieces[j].line : pieces[i].s0 < pieces[j].s0;
  });
  auto under = [&](std::int64_t line, double s) {
    // The last visible piece of `line` starting at or before s.
    auto after = std::upper_bound(visible.begin(), visible.end(), std::make_pair(line, s),
                                  [&](const std::pair<std::int64_t, double>& key, std::size_t k) {
                                    return key.first != pieces[k].line ? key.first < pieces[k].line
                                                                       : key.second < pieces[k].s0;
                                  });
    if (after == visible.begin()) return false;
    const LinePiece& v = pieces[*(after - 1)];
    return v.line == line && v.s0 <= s && s <= v.s1;
  };
  auto apply = [&](std::int64_t line, double a0, double a1, std::int64_t other, double b0, double b1) {
    const double lo = std::min(a0, a1) - slack, hi = std::max(a0, a1) + slack;
    auto first = std::lower_bound(hidden.begin(), hidden.end(), std::make_pair(line, lo),
                                  [&](std::size_t k, const std::pair<std::int64_t, double>& key) {
                                    return pieces[k].line != key.first ? pieces[k].line < key.first
                                                                       : middle(k) < key.second;
                                  });
    const double span = a1 - a0;
    for (auto it = first; it != hidden.end() && pieces[*it].line == line && middle(*it) <= hi; ++it) {
      const double f = span != 0.0 ? (middle(*it) - a0) / span : 0.5;
      if (under(other, b0 + f * (b1 - b0))) drop[*it] = 1;
    }
  };
  for (const LineOverlap& o : overlaps) {
    apply(o.line, o.a0, o.a1, o.other, o.b0, o.b1);
    apply(o.other, o.b0, o.b1, o.line, o.a0, o.a1);
  }
  return drop;
}

}  // namespace illustrator
