#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "src/core/parallel.h"
#include "src/core/rng.h"
#include "src/nav/greedy_follower.h"
#include "tests/nav/house_navmesh.h"
#include "tests/nav/test_scenes.h"

namespace bn {
namespace {

constexpr float kPi = 3.14159265358979323846f;

std::shared_ptr<NavMesh> House() { return test::HouseNavMesh(); }

struct Pair {
  AgentPose start;
  Vec3f goal;
};

// Start/goal pairs on the house's main floor, at least 1 m apart along the navmesh.
std::vector<Pair> RandomPairs(const NavMesh& nav, int n, uint64_t seed) {
  const int floor = nav.IslandId({4, 0, 4});
  std::vector<Pair> pairs;
  for (uint64_t k = 0; static_cast<int>(pairs.size()) < n; ++k) {
    CounterRng rng(seed, k, 0);
    Pair p;
    p.start.position = *nav.RandomNavigablePoint(rng, floor);
    p.start.yaw_rad = static_cast<float>(rng.Uniform(-kPi, kPi));
    p.goal = *nav.RandomNavigablePoint(rng, floor);
    if (nav.GeodesicDistance(p.start.position, p.goal) > 1.0f) pairs.push_back(p);
  }
  return pairs;
}

TEST(GreedyFollower, FindPathReachesRandomGoalsAndReplaysExactly) {
  auto nav = House();
  GreedyFollowerConfig cfg;
  cfg.goal_radius_m = 0.25f;
  for (const Pair& p : RandomPairs(*nav, 40, 31)) {
    const FollowerPath path = FindFollowerPath(*nav, cfg, p.start, &p.goal, 1);
    ASSERT_EQ(path.status, FollowerStatus::kOk) << FollowerStatusName(path.status);
    ASSERT_FALSE(path.actions.empty());
    EXPECT_EQ(path.actions.back(), Action::kStop);
    AgentPose pose = p.start;
    int forward = 0;
    for (Action a : path.actions) {
      pose = StepAgent(*nav, pose, a, cfg.dynamics);
      forward += a == Action::kMoveForward;
    }
    EXPECT_EQ(pose.position, path.end_pose.position);
    EXPECT_EQ(pose.yaw_rad, path.end_pose.yaw_rad);
    const float remaining = nav->GeodesicDistance(pose.position, p.goal);
    EXPECT_LT(remaining, cfg.goal_radius_m);
    // Bounds on the distance walked. (The geodesic itself is no lower bound: Detour's corridor choice is
    // not always the shortest, and the greedy walk can find a shorter way.)
    const float geodesic = nav->GeodesicDistance(p.start.position, p.goal);
    EXPECT_GE(forward * 0.25f + 1e-3f, Distance(p.start.position, p.goal) - cfg.goal_radius_m);
    EXPECT_LT(forward * 0.25f, 1.6f * geodesic + 2.0f);
  }
}

TEST(GreedyFollower, NextActionLoopReachesRandomGoals) {
  auto nav = House();
  GreedyFollowerConfig cfg;
  cfg.goal_radius_m = 0.5f;  // the seed code's ShortestPathFollower radius
  for (const Pair& p : RandomPairs(*nav, 25, 37)) {
    GreedyFollower follower(*nav, cfg);
    AgentPose pose = p.start;
    bool stopped = false;
    for (int step = 0; step < 1000 && !stopped; ++step) {
      const FollowerDecision d = follower.NextAction(pose, p.goal);
      ASSERT_EQ(d.status, FollowerStatus::kOk);
      if (d.action == Action::kStop) {
        stopped = true;
        EXPECT_LT(d.geodesic_m, cfg.goal_radius_m);
      } else {
        pose = StepAgent(*nav, pose, d.action, cfg.dynamics);
      }
    }
    EXPECT_TRUE(stopped);
    EXPECT_LT(nav->GeodesicDistance(pose.position, p.goal), cfg.goal_radius_m);
  }
}

TEST(GreedyFollower, StopsAtOnceWithinTheGoalRadius) {
  auto nav = House();
  const AgentPose start{*nav->Snap({4, 0, 4}), 0};
  const Vec3f goal = start.position + Vec3f{0.1f, 0, 0};
  GreedyFollowerConfig cfg;
  const FollowerPath path = FindFollowerPath(*nav, cfg, start, &goal, 1);
  ASSERT_EQ(path.status, FollowerStatus::kOk);
  ASSERT_EQ(path.actions.size(), 1u);
  EXPECT_EQ(path.actions[0], Action::kStop);
  GreedyFollower follower(*nav, cfg);
  EXPECT_EQ(follower.NextAction(start, goal).action, Action::kStop);
}

TEST(GreedyFollower, StraightAheadGoalIsAllForwardSteps) {
  auto nav = House();
  const AgentPose start{*nav->Snap({1.0f, 0, 4.0f}), 0};  // faces -z
  const Vec3f goal = *nav->Snap({1.0f, 0, 2.76f});        // 1.24 m straight ahead
  GreedyFollowerConfig cfg;
  cfg.goal_radius_m = 0.1f;
  const FollowerPath path = FindFollowerPath(*nav, cfg, start, &goal, 1);
  ASSERT_EQ(path.status, FollowerStatus::kOk);
  const std::vector<Action> expected = {Action::kMoveForward, Action::kMoveForward, Action::kMoveForward,
                                        Action::kMoveForward, Action::kMoveForward, Action::kStop};
  EXPECT_EQ(path.actions, expected);
}

TEST(GreedyFollower, GoalBehindTurnsFirst) {
  auto nav = House();
  const AgentPose start{*nav->Snap({1.0f, 0, 3.0f}), 0};  // faces -z, goal is at +z
  const Vec3f goal = *nav->Snap({1.0f, 0, 4.5f});
  GreedyFollowerConfig cfg;
  GreedyFollower follower(*nav, cfg);
  const Action first = follower.NextAction(start, goal).action;
  EXPECT_TRUE(first == Action::kTurnLeft || first == Action::kTurnRight);
}

TEST(GreedyFollower, UnreachableGoalIsReported) {
  auto built = NavMesh::Build(test::TwoFloorScene(), NavMeshSettings());
  ASSERT_TRUE(built.ok());
  const NavMesh& nav = **built;
  const AgentPose start{*nav.Snap({2, 0, 2}), 0};
  const Vec3f goal = *nav.Snap({8, 0, 2});
  GreedyFollowerConfig cfg;
  const FollowerPath path = FindFollowerPath(nav, cfg, start, &goal, 1);
  EXPECT_EQ(path.status, FollowerStatus::kUnreachable);
  GreedyFollower follower(nav, cfg);
  const FollowerDecision d = follower.NextAction(start, goal);
  EXPECT_EQ(d.status, FollowerStatus::kUnreachable);
  EXPECT_EQ(d.action, Action::kStop);
  EXPECT_EQ(OptimalActionCount(nav, cfg, start, &goal, 1), -1);
}

TEST(GreedyFollower, NoImprovingPrimitiveIsStuck) {
  // Standing exactly on the goal with radius 0: every primitive moves away or collides.
  auto nav = House();
  const AgentPose start{*nav->Snap({4, 0, 4}), 0};
  GreedyFollowerConfig cfg;
  cfg.goal_radius_m = 0;
  const FollowerPath path = FindFollowerPath(*nav, cfg, start, &start.position, 1);
  EXPECT_EQ(path.status, FollowerStatus::kStuck);
  GreedyFollower follower(*nav, cfg);
  EXPECT_EQ(follower.NextAction(start, start.position).status, FollowerStatus::kStuck);
}

TEST(GreedyFollower, ActionBudgetIsReported) {
  auto nav = House();
  const Pair p = RandomPairs(*nav, 1, 41)[0];
  const FollowerPath path = FindFollowerPath(*nav, GreedyFollowerConfig(), p.start, &p.goal, 1, 2);
  EXPECT_EQ(path.status, FollowerStatus::kTooLong);
  EXPECT_GE(path.actions.size(), 2u);
}

TEST(GreedyFollower, MultiGoalHeadsForTheNearestGoal) {
  auto nav = House();
  const AgentPose start{*nav->Snap({2.5f, 0, 3.0f}), 0};
  const Vec3f goals[] = {*nav->Snap({8, 0, 8}), *nav->Snap({3.2f, 0, 1.0f})};
  GreedyFollowerConfig cfg;
  const FollowerPath both = FindFollowerPath(*nav, cfg, start, goals, 2);
  const FollowerPath near = FindFollowerPath(*nav, cfg, start, &goals[1], 1);
  ASSERT_EQ(both.status, FollowerStatus::kOk);
  EXPECT_EQ(both.actions, near.actions);
  int used = -1;
  EXPECT_EQ(OptimalActionCount(*nav, cfg, start, goals, 2, &used), static_cast<int>(near.actions.size()));
  EXPECT_EQ(used, 1);
}

TEST(GreedyFollower, OptimalActionCountSkipsGoalsThatFail) {
  auto built = NavMesh::Build(test::TwoFloorScene(), NavMeshSettings());
  ASSERT_TRUE(built.ok());
  const NavMesh& nav = **built;
  const AgentPose start{*nav.Snap({1, 0, 2}), -kPi / 2};                  // faces +x
  const Vec3f goals[] = {*nav.Snap({7, 0, 2}), *nav.Snap({3.1f, 0, 2})};  // the first is on the other floor
  int used = -1;
  const int count = OptimalActionCount(nav, GreedyFollowerConfig(), start, goals, 2, &used);
  EXPECT_EQ(used, 1);
  EXPECT_EQ(count, 9);  // 8 x 0.25 m leave 0.1 m (< 0.25) of the 2.1 m, then STOP
}

TEST(GreedyFollower, ParallelEpisodesMatchSequential) {
  auto nav = House();
  const std::vector<Pair> pairs = RandomPairs(*nav, 16, 43);
  auto run = [&](int threads) {
    ThreadLimit limit(threads);
    std::vector<std::vector<Action>> out(pairs.size());
    ParallelFor(pairs.size(), [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) {
        out[i] = FindFollowerPath(*nav, GreedyFollowerConfig(), pairs[i].start, &pairs[i].goal, 1).actions;
      }
    });
    return out;
  };
  EXPECT_EQ(run(1), run(2));
}

}  // namespace
}  // namespace bn
