#include <gtest/gtest.h>

#include <cmath>

#include "src/sim/metrics.h"

namespace bn {
namespace {

TEST(Metrics, SuccessNeedsStopWithinRadius) {
  EpisodeOutcome o;
  o.stop_called = true;
  o.start_distance_m = 4.0f;
  o.final_distance_m = 0.2f;
  o.path_length_m = 5.0f;
  o.actions = 40;
  o.optimal_actions = 30;
  EpisodeMetrics m = ComputeMetrics(o, 0.25f);
  EXPECT_EQ(m.success, 1.f);
  EXPECT_FLOAT_EQ(m.spl, 4.0f / 5.0f);
  EXPECT_FLOAT_EQ(m.soft_spl, (1.f - 0.2f / 4.f) * 0.8f);
  EXPECT_FLOAT_EQ(m.aspl, 30.f / 40.f);

  o.final_distance_m = 0.25f;  // strictly less than the radius is required
  EXPECT_EQ(ComputeMetrics(o, 0.25f).success, 0.f);
  o.final_distance_m = 0.1f;
  o.stop_called = false;  // timeout near the goal: no success, SoftSPL still counts
  m = ComputeMetrics(o, 0.25f);
  EXPECT_EQ(m.success, 0.f);
  EXPECT_EQ(m.spl, 0.f);
  EXPECT_GT(m.soft_spl, 0.f);
  EXPECT_EQ(m.aspl, 0.f);
}

TEST(Metrics, PathShorterThanGeodesicCapsAtOne) {
  EpisodeOutcome o;
  o.stop_called = true;
  o.start_distance_m = 3.f;
  o.final_distance_m = 0.f;
  o.path_length_m = 2.9f;  // can happen when the goal radius is reached early
  o.actions = 10;
  o.optimal_actions = 12;  // fewer actions than the follower: ASPL caps at 1
  EpisodeMetrics m = ComputeMetrics(o, 0.25f);
  EXPECT_FLOAT_EQ(m.spl, 1.f);
  EXPECT_FLOAT_EQ(m.aspl, 1.f);
}

TEST(Metrics, UnreachableGoalScoresZero) {
  EpisodeOutcome o;
  o.stop_called = true;
  o.start_distance_m = INFINITY;
  o.final_distance_m = INFINITY;
  o.actions = 3;
  EpisodeMetrics m = ComputeMetrics(o, 0.25f);
  EXPECT_EQ(m.success, 0.f);
  EXPECT_EQ(m.spl, 0.f);
  EXPECT_EQ(m.soft_spl, 0.f);
}

}  // namespace
}  // namespace bn
