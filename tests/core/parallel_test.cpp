#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "src/core/parallel.h"

namespace bn {
namespace {

TEST(ParallelFor, CoversEveryIndexOnce) {
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    std::vector<std::atomic<int>> hits(1000);
    ParallelFor(hits.size(), [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) hits[i]++;
    });
    for (auto& h : hits) ASSERT_EQ(h.load(), 1);
    EXPECT_LE(MaxThreads(), threads);
  }
}

TEST(ParallelFor, ThreadIndexWithinBounds) {
  ThreadLimit limit(2);
  std::atomic<bool> ok{true};
  ParallelFor(10000, [&](size_t, size_t) {
    const int t = ThreadIndex();
    if (t < 0 || t >= MaxThreads()) ok = false;
  });
  EXPECT_TRUE(ok.load());
}

}  // namespace
}  // namespace bn
