// The split parameters of a drawing's candidate lines (illustrator/hlr.py,
// split_parameters): every candidate's own ends and what its pairs found, gathered per
// candidate and sorted there. A counting pass by candidate and a sort within each
// candidate's few values replace a sort of all of them by (candidate, value): the
// drawing's crossings number tens of thousands, a candidate's a handful.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace illustrator {

// values[k] splits candidate owners[k] (0 <= owners[k] < count). Writes, per candidate
// in order, its values clamped to [0, 1] and ascending, a value dropped where it lies
// within `merge` of the one before it in that order, the last one replaced by 1; every
// candidate is taken to hold 0 and 1 too.
inline void sorted_splits(std::size_t count, const std::int64_t* owners, const double* values,
                                 std::size_t n, double merge, std::vector<double>& out_values,
                                 std::vector<std::int64_t>& out_owners) {
  std::vector<std::size_t> start(count + 1, 0);
  for (std::size_t k = 0; k < n; ++k) ++start[std::size_t(owners[k]) + 1];
  for (std::size_t c = 0; c < count; ++c) start[c + 1] += start[c] + 2;  // with 0 and 1
  std::vector<double> bucket(start[count]);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t c = 0; c < count; ++c) {
    bucket[fill[c]++] = 0.0;
    bucket[fill[c]++] = 1.0;
  }
  for (std::size_t k = 0; k < n; ++k) bucket[fill[std::size_t(owners[k])]++] = std::clamp(values[k], 0.0, 1.0);
  out_values.clear();
  out_owners.clear();
  out_values.reserve(bucket.size());
  out_owners.reserve(bucket.size());
  for (std::size_t c = 0; c < count; ++c) {
    double* first = bucket.data() + start[c];
    double* last = bucket.data() + start[c + 1];
    std::sort(first, last);
    for (const double* v = first; v != last; ++v)
      if (v == first || *v - v[-1] > merge) {
        out_values.push_back(*v);
        out_owners.push_back(std::int64_t(c));
      }
    out_values.back() = 1.0;
  }
}

}  // namespace illustrator
