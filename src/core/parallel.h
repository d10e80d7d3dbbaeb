#pragma once
// Parallel loops over episodes, tiles or scenes. TBB stays inside parallel.cpp.
#include <cstddef>
#include <functional>
#include <memory>

namespace bn {

// Calls body(begin, end) on disjoint chunks covering [0, n); chunks are at least `grain` long.
void ParallelFor(size_t n, const std::function<void(size_t begin, size_t end)>& body, size_t grain = 1);

// The worker's index in [0, MaxThreads()): selects per-thread scratch (e.g. one Detour query each).
int ThreadIndex();
// Upper bound on ThreadIndex()+1 under the current limit.
int MaxThreads();
// How many per-thread scratch objects cover every ThreadIndex() a loop can see: TBB may hand out arena slot
// indices up to the hardware concurrency even under a lower thread limit, so max(MaxThreads(), cores, 1).
int ThreadIndexBound();

// While alive, at most `threads` workers run parallel loops (0 = all cores).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Flush-to-zero / denormals-are-zero for the calling thread (Embree's advice for ray tracing).
void EnableFlushToZero();

}  // namespace bn
