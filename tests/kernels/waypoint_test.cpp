#include "kernels/waypoint.h"

#include <gtest/gtest.h>

#include <vector>

namespace bn::kernels {
namespace {

TEST(InitialWaypointIndex, FifthPointOrLastOrTarget) {
  EXPECT_EQ(InitialWaypointIndex(0), -1);
  EXPECT_EQ(InitialWaypointIndex(1), 0);
  EXPECT_EQ(InitialWaypointIndex(4), 3);
  EXPECT_EQ(InitialWaypointIndex(5), 4);
  EXPECT_EQ(InitialWaypointIndex(30), 4);
}

std::vector<Point2d> Line(int n) {
  std::vector<Point2d> p;
  for (int i = 0; i < n; ++i) p.push_back({0.2 * i, 0.0});
  return p;
}

TEST(AdvanceWaypoint, SkipsFiveAndLooksTwoAhead) {
  const std::vector<Point2d> path = Line(10);
  std::size_t begin = 0;
  Point2d wp = path[4];
  // Far from the waypoint: nothing changes.
  EXPECT_FALSE(AdvanceWaypoint(path, &begin, 0.0, 0.0, {}, &wp));
  // Within 0.6 m of path[4] (x = 0.8): path = path[5:], waypoint = path[5 + 2].
  EXPECT_TRUE(AdvanceWaypoint(path, &begin, 0.3, 0.0, {}, &wp));
  EXPECT_EQ(begin, 5u);
  EXPECT_DOUBLE_EQ(wp.x, path[7].x);
  // Remaining 5 points: skip min(5, 4) = 4 -> one point left, the waypoint is the last point.
  EXPECT_TRUE(AdvanceWaypoint(path, &begin, 1.3, 0.0, {}, &wp));
  EXPECT_EQ(begin, 9u);
  EXPECT_DOUBLE_EQ(wp.x, path[9].x);
  // One point left: skip 0, the waypoint stays the last point.
  EXPECT_TRUE(AdvanceWaypoint(path, &begin, 1.8, 0.0, {}, &wp));
  EXPECT_EQ(begin, 9u);
  EXPECT_DOUBLE_EQ(wp.x, path[9].x);
}

TEST(AdvanceWaypoint, ShortRemainderUsesTheLastPoint) {
  const std::vector<Point2d> path = Line(7);
  std::size_t begin = 0;
  Point2d wp = path[4];
  EXPECT_TRUE(AdvanceWaypoint(path, &begin, 0.8, 0.0, {}, &wp));
  EXPECT_EQ(begin, 5u);               // 2 points remain
  EXPECT_DOUBLE_EQ(wp.x, path[6].x);  // len < 3 -> path[-1]
}

TEST(AdvanceWaypoint, EmptyPathKeepsTheTarget) {
  const std::vector<Point2d> path;
  std::size_t begin = 0;
  Point2d wp{1.0, 1.0};
  EXPECT_FALSE(AdvanceWaypoint(path, &begin, 1.0, 1.0, {}, &wp));
  EXPECT_DOUBLE_EQ(wp.x, 1.0);
}

TEST(AdvanceWaypoint, RadiusIsStrict) {
  const std::vector<Point2d> path = Line(10);
  std::size_t begin = 0;
  Point2d wp = path[4];
  EXPECT_FALSE(AdvanceWaypoint(path, &begin, 0.8 - 0.6, 0.0, {}, &wp));  // exactly 0.6 m away
}

}  // namespace
}  // namespace bn::kernels
