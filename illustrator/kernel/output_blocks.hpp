// Memory for the binding's output arrays. A million rays' hit columns are 60 MB, and
// fresh memory costs a page fault the first time each 4 KiB page is written (the
// operating system clears it then): 20 to 100 ns a ray for the seven hit columns,
// measured, as much as the whole hit on a sphere. Large blocks are therefore backed by
// transparent huge pages where the system grants them on request (one fault per 2 MiB
// instead of 512), and recycled: a block numpy frees waits in a small pool for the next
// call that needs as much, its pages already mapped.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace illustrator {

// Blocks below this size come from operator new: their faults are few, and a pool of
// them would only hold memory.
constexpr std::size_t kPooledBlockBytes = std::size_t(1) << 20;
// The huge page size, and the alignment of pooled blocks so that madvise can map them
// whole (x86-64 and aarch64 with 4 KiB base pages).
constexpr std::size_t kHugePageBytes = std::size_t(2) << 20;
// At most this much memory waits for reuse: the outputs of a few calls on a million
// rays, not a renderer's whole history.
constexpr std::size_t kPoolBytes = std::size_t(256) << 20;
// A waiting block serves a request at least this fraction of its size (a block much
// larger than asked for would hold memory the caller does not use).
constexpr std::size_t kReuseFraction = 2;

class OutputBlocks {
 public:
  // The process's one pool (the binding's arrays outlive any call). Never destroyed:
  // an array freed while the process exits must still find it.
  static OutputBlocks& shared() {
    static OutputBlocks* pool = new OutputBlocks;
    return *pool;
  }

  // At least `bytes` of memory aligned for any scalar, released with give().
  void* take(std::size_t bytes) {
    const std::size_t need = bytes + kHeaderBytes;
    if (need < kPooledBlockBytes) return with_header(::operator new(need), 0);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (auto it = waiting_.begin(); it != waiting_.end(); ++it)
        if (it->capacity >= need && it->capacity / kReuseFraction <= need) {
          const Block b = *it;
          held_ -= b.capacity;
          waiting_.erase(it);
          return with_header(b.base, b.capacity);
        }
    }
    const std::size_t capacity = (need + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    void* base = std::aligned_alloc(kHugePageBytes, capacity);
    if (base == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(base, capacity, MADV_HUGEPAGE);  // a hint: refused, the block works with small pages
#endif
    return with_header(base, capacity);
  }

  // Return a block from take() to the pool, or to the system when it is small or the
  // pool is full (the oldest waiting blocks go first).
  void give(void* data) noexcept {
    void* base = static_cast<char*>(data) - kHeaderBytes;
    const std::size_t capacity = *static_cast<std::size_t*>(base);
    if (capacity == 0) {
      ::operator delete(base);
      return;
    }
    if (capacity > kPoolBytes) {
      std::free(base);
      return;
    }
    const std::lock_guard<std::mutex> lock(mutex_);
    while (held_ + capacity > kPoolBytes) {
      std::free(waiting_.front().base);
      held_ -= waiting_.front().capacity;
      waiting_.pop_front();
    }
    waiting_.push_back({base, capacity});
    held_ += capacity;
  }

 private:
  // Each block starts with its capacity (0: from operator new), in a header as wide as
  // a cache line so that the data stays aligned.
  static constexpr std::size_t kHeaderBytes = 64;
  static void* with_header(void* base, std::size_t capacity) {
    *static_cast<std::size_t*>(base) = capacity;
    return static_cast<char*>(base) + kHeaderBytes;
  }

  struct Block {
    void* base;
    std::size_t capacity;
  };
  std::mutex mutex_;
  std::deque<Block> waiting_;
  std::size_t held_ = 0;
};

}  // namespace illustrator
