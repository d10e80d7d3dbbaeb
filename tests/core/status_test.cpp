#include <gtest/gtest.h>

#include "src/core/status.h"

namespace bn {
namespace {

Result<int> ParsePositive(int v) {
  if (v <= 0) return InvalidArgument("value must be > 0, got " + std::to_string(v));
  return v;
}

Result<int> Doubled(int v) {
  BN_ASSIGN_OR_RETURN(int x, ParsePositive(v));
  return 2 * x;
}

TEST(Status, ResultCarriesValueOrError) {
  EXPECT_TRUE(Doubled(3).ok());
  EXPECT_EQ(*Doubled(3), 6);
  auto bad = Doubled(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().With("field x").message(), "field x: value must be > 0, got -1");
}

}  // namespace
}  // namespace bn
