// Batches over all cores, on a pool of worker threads started once and kept. The
// binding releases the GIL around these calls; the work items write to disjoint slots
// of preallocated outputs.
#pragma once

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <new>
#include <thread>
#include <type_traits>

namespace illustrator {

// Below this many items per thread, handing work to another thread costs more than
// the work it spreads.
constexpr std::size_t kMinItemsPerThread = 64;

// Worker threads that wait for jobs, so that a batch does not start threads of its own,
// and does not wait for a helper that has not started by the time the caller's share is
// done. Threads started for each call, and joined, made a call of curve_boxes over 128
// curves take 111 to 160 us (the median of 3,000 calls, in three runs) on this
// project's 2-core virtual machines, against 35 to 57 us with the pool; a drawing makes
// some twenty such calls.
class WorkerPool {
 public:
  // The process's pool (started on first use), or null on a pool thread: a batch
  // started inside a batch runs on its caller's thread.
  static WorkerPool* get() {
    if (on_pool_thread()) return nullptr;
    static const bool registered = (pthread_atfork(nullptr, nullptr, forget_in_child) == 0);
    (void)registered;
    std::lock_guard<std::mutex> lock(instance_mutex());
    WorkerPool*& pool = instance();
    // Never destroyed: worker threads still wait on it while the process exits.
    if (pool == nullptr) pool = new WorkerPool(std::max(1u, std::thread::hardware_concurrency()) - 1);
    return pool;
  }

  // Runs job(context) on the caller's thread and on up to `helpers` pool threads (at
  // most one fewer than the cores), those that take it up before the caller's share is
  // done (a job hands out its work as it is asked for, to any number of threads);
  // returns when all of them are done. False, having run nothing, if another batch
  // holds the pool (Python threads calling the kernel at once).
  bool run(void (*job)(void*), void* context, int helpers) {
    if (busy_.exchange(true, std::memory_order_acquire)) return false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = job;
      context_ = context;
      unclaimed_ = helpers;
      ++generation_;
    }
    wake_.notify_all();
    job(context);
    {
      // A helper that wakes only now would find no work left; waiting for it to wake
      // (50 us and more on these virtual machines) would cost more than the batch.
      std::unique_lock<std::mutex> lock(mutex_);
      unclaimed_ = 0;
      done_.wait(lock, [&] { return running_ == 0; });
    }
    busy_.store(false, std::memory_order_release);
    return true;
  }

 private:
  explicit WorkerPool(unsigned count) {
    for (unsigned k = 0; k < count; ++k) std::thread([this] { serve(); }).detach();
  }

  void serve() {
    on_pool_thread() = true;
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [&] { return generation_ != seen; });
      seen = generation_;
      if (unclaimed_ == 0) continue;  // done already, or a job for fewer helpers
      --unclaimed_;
      ++running_;
      void (*job)(void*) = job_;
      void* context = context_;
      lock.unlock();
      job(context);
      lock.lock();
      if (--running_ == 0) done_.notify_one();
    }
  }

  static bool& on_pool_thread() {
    static thread_local bool flag = false;
    return flag;
  }
  static WorkerPool*& instance() {
    static WorkerPool* pool = nullptr;
    return pool;
  }
  static std::mutex& instance_mutex() {
    static std::mutex m;
    return m;
  }
  // A forked child has none of the parent's threads (and its locks may be held by
  // threads that are gone): it starts a pool of its own on first use.
  static void forget_in_child() {
    new (&instance_mutex()) std::mutex;
    instance() = nullptr;
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::uint64_t generation_ = 0;
  int unclaimed_ = 0, running_ = 0;
  void (*job_)(void*) = nullptr;
  void* context_ = nullptr;
  std::atomic<bool> busy_{false};
};

// Calls body(begin, end) on consecutive ranges covering [0, count), handed out in
// chunks from an atomic counter, so uneven items (a hard polynomial among easy ones) do
// not idle a core; within a range, items that share work with their neighbours run in
// order. Callers whose items are much larger than one ray or one polynomial pass a
// smaller min_items_per_thread. Where the pool is held (a batch inside a batch, or
// another Python thread's), the ranges run on the caller's thread.
template <class Body>
void parallel_ranges(std::size_t count, Body&& body, std::size_t min_items_per_thread = kMinItemsPerThread) {
  static const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads = std::min(cores, count / std::max<std::size_t>(1, min_items_per_thread));
  // The pool has a thread for every core but the caller's: threads - 1 of them help.
  WorkerPool* pool = threads > 1 ? WorkerPool::get() : nullptr;
  if (pool == nullptr) {
    if (count > 0) body(std::size_t(0), count);
    return;
  }
  const int helpers = int(threads - 1);
  const std::size_t chunk = std::max<std::size_t>(1, count / (threads * 16));
  struct Job {
    std::size_t count, chunk;
    std::atomic<std::size_t> next{0};
    std::remove_reference_t<Body>* body;
    static void run(void* self) {
      Job& job = *static_cast<Job*>(self);
      while (true) {
        const std::size_t begin = job.next.fetch_add(job.chunk);
        if (begin >= job.count) return;
        (*job.body)(begin, std::min(job.count, begin + job.chunk));
      }
    }
  };
  Job job{count, chunk, {}, &body};
  if (!pool->run(&Job::run, &job, helpers)) body(std::size_t(0), count);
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
