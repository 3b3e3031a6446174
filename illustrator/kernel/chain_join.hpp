// Pieces of drawing lines joined end to end into chains (illustrator/hlr.py,
// chain_pieces): a greedy walk over a grid of end points. Each piece not yet used starts
// a chain, which grows forward from its free end, then backward from its start, by the
// first unused piece with an end within `join` of it. Candidates are looked for in the
// nine grid cells around the end (cell side `join`, so every end within reach is among
// them), the cells in a fixed order and the ends in each in the order they were given:
// the same input always gives the same chains.
#pragma once

#include <cmath>
#include <cstdint>
#include <deque>
#include <unordered_map>
#include <vector>

namespace illustrator {

struct ChainLink {
  int piece;
  bool reversed;
};

namespace detail {

struct CellKey {
  std::int64_t x, y;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y; }
};

struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    return std::hash<std::int64_t>()(k.x * 0x9E3779B97F4A7C15LL ^ k.y);
  }
};

}  // namespace detail

// ends: 4 doubles per piece (x0, y0, x1, y1: its start and end). Pieces are joined only
// within one group; groups are walked in increasing id, pieces in increasing index.
// Writes each chain's links in order to `links` and its first link's index to `first`
// (one entry per chain, plus the total at the end).
inline void join_chains(const double* ends, const std::int64_t* group, std::size_t count, double join,
                        std::vector<ChainLink>& links, std::vector<std::int64_t>& first) {
  using detail::CellKey;
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t g = std::size_t(group[k]);
    if (g >= members.size()) members.resize(g + 1);
    members[g].push_back(k);
  }
  std::vector<char> used(count, 0);
  auto cell = [&](double x, double y) {
    return CellKey{std::int64_t(std::nearbyint(x / join)), std::int64_t(std::nearbyint(y / join))};
  };
  std::unordered_map<CellKey, std::vector<std::int64_t>, detail::CellHash> grid;
  std::deque<ChainLink> chain;
  for (const auto& group_members : members) {
    grid.clear();
    for (std::size_t k : group_members)
      for (int end = 0; end < 2; ++end)
        grid[cell(ends[4 * k + 2 * end], ends[4 * k + 2 * end + 1])].push_back(std::int64_t(2 * k + end));
    // The first unused piece end within join of (x, y), as 2 * piece + end; -1 if none.
    auto near = [&](double x, double y) -> std::int64_t {
      const CellKey base = cell(x, y);
      for (std::int64_t dx = -1; dx <= 1; ++dx)
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          const auto found = grid.find({base.x + dx, base.y + dy});
          if (found == grid.end()) continue;
          for (std::int64_t e : found->second) {
            if (used[std::size_t(e / 2)]) continue;
            const double ex = ends[2 * e] - x, ey = ends[2 * e + 1] - y;
            if (std::sqrt(ex * ex + ey * ey) <= join) return e;
          }
        }
      return -1;
    };
    for (std::size_t k : group_members) {
      if (used[k]) continue;
      used[k] = 1;
      chain.assign(1, ChainLink{int(k), false});
      // Forward from the end: a piece joined by its start runs as it is.
      double x = ends[4 * k + 2], y = ends[4 * k + 3];
      for (std::int64_t e; (e = near(x, y)) >= 0;) {
        const std::size_t j = std::size_t(e / 2);
        used[j] = 1;
        const bool reversed = e % 2 == 1;
        chain.push_back({int(j), reversed});
        x = ends[4 * j + (reversed ? 0 : 2)];
        y = ends[4 * j + (reversed ? 1 : 3)];
      }
      // Backward from the start: a piece joined by its end runs as it is.
      x = ends[4 * k];
      y = ends[4 * k + 1];
      for (std::int64_t e; (e = near(x, y)) >= 0;) {
        const std::size_t j = std::size_t(e / 2);
        used[j] = 1;
        const bool reversed = e % 2 == 0;
        chain.push_front({int(j), reversed});
        x = ends[4 * j + (reversed ? 2 : 0)];
        y = ends[4 * j + (reversed ? 3 : 1)];
      }
      first.push_back(std::int64_t(links.size()));
      links.insert(links.end(), chain.begin(), chain.end());
    }
  }
  first.push_back(std::int64_t(links.size()));
}

}  // namespace illustrator
