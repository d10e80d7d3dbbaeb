#include "src/core/parallel.h"

#include <algorithm>
#include <thread>

#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>

namespace bn {

void ParallelFor(size_t n, const std::function<void(size_t, size_t)>& body, size_t grain) {
  if (n == 0) return;
  if (MaxThreads() == 1 || n <= grain) {
    body(0, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                    [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
}

int ThreadIndex() {
  const int index = tbb::this_task_arena::current_thread_index();
  return index < 0 ? 0 : index;
}

int MaxThreads() {
  return static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

int ThreadIndexBound() {
  // Read once: hardware_concurrency() can read /sys on every call, and the stages ask for this every step.
  static const int cores = static_cast<int>(std::thread::hardware_concurrency());
  return std::max({MaxThreads(), cores, 1});
}

struct ThreadLimit::Impl {
  std::unique_ptr<tbb::global_control> control;
};

ThreadLimit::ThreadLimit(int threads) : impl_(std::make_unique<Impl>()) {
  if (threads > 0) {
    impl_->control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                           static_cast<size_t>(threads));
  }
}

ThreadLimit::~ThreadLimit() = default;

void EnableFlushToZero() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

}  // namespace bn
