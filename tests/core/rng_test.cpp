#include <gtest/gtest.h>

#include <set>

#include "src/core/rng.h"

namespace bn {
namespace {

TEST(Philox, MatchesRandom123KnownAnswer) {
  // Known-answer vectors published with Random123 (philox4x32_10).
  auto zero = Philox4x32({0, 0, 0, 0}, {0, 0});
  EXPECT_EQ(zero[0], 0x6627e8d5u);
  EXPECT_EQ(zero[1], 0xe169c58du);
  EXPECT_EQ(zero[2], 0xbc57ac4cu);
  EXPECT_EQ(zero[3], 0x9b00dbd8u);
  auto ones = Philox4x32({0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu}, {0xffffffffu, 0xffffffffu});
  EXPECT_EQ(ones[0], 0x408f276du);
  EXPECT_EQ(ones[1], 0x41c83b0eu);
  EXPECT_EQ(ones[2], 0xa20bc7c6u);
  EXPECT_EQ(ones[3], 0x6d5451fdu);
}

TEST(CounterRng, SameKeySameStream) {
  CounterRng a(7, HashString("scene/ep1"), 3), b(7, HashString("scene/ep1"), 3);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.NextU32(), b.NextU32());
}

TEST(CounterRng, DifferentKeysDiffer) {
  CounterRng a(7, HashString("scene/ep1"), 3), b(7, HashString("scene/ep2"), 3), c(8, HashString("scene/ep1"), 3),
      d(7, HashString("scene/ep1"), 4);
  const uint64_t va = a.NextU64();
  EXPECT_NE(va, b.NextU64());
  EXPECT_NE(va, c.NextU64());
  EXPECT_NE(va, d.NextU64());
}

TEST(CounterRng, UniformRangeAndIntBounds) {
  CounterRng r(1, 2, 3);
  std::set<uint32_t> seen;
  for (int i = 0; i < 10000; ++i) {
    const double u = r.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const uint32_t k = r.UniformInt(4);
    ASSERT_LT(k, 4u);
    seen.insert(k);
  }
  EXPECT_EQ(seen.size(), 4u);
}

}  // namespace
}  // namespace bn
