// Batches over all cores with std::thread. The binding releases the GIL around these
// calls; the work items write to disjoint slots of preallocated outputs.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace illustrator {

// Below this many items per thread, starting threads (~20 us each) costs more than
// the work it spreads.
constexpr std::size_t kMinItemsPerThread = 64;

// Calls body(begin, end) on consecutive ranges covering [0, count), handed out in
// chunks from an atomic counter, so uneven items (a hard polynomial among easy ones) do
// not idle a core; within a range, items that share work with their neighbours run in
// order. Callers whose items are much larger than one ray or one polynomial pass a
// smaller min_items_per_thread.
template <class Body>
void parallel_ranges(std::size_t count, Body&& body, std::size_t min_items_per_thread = kMinItemsPerThread) {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads = std::min(cores, count / std::max<std::size_t>(1, min_items_per_thread));
  if (threads <= 1) {
    if (count > 0) body(std::size_t(0), count);
    return;
  }
  const std::size_t chunk = std::max<std::size_t>(1, count / (threads * 16));
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    while (true) {
      const std::size_t begin = next.fetch_add(chunk);
      if (begin >= count) return;
      body(begin, std::min(count, begin + chunk));
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
}

// Calls body(i) for i in [0, count), as parallel_ranges hands them out.
template <class Body>
void parallel_for(std::size_t count, Body&& body, std::size_t min_items_per_thread = kMinItemsPerThread) {
  parallel_ranges(
      count, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) body(i);
      },
      min_items_per_thread);
}

}  // namespace illustrator
