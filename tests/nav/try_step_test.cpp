#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "src/core/parallel.h"
#include "src/core/rng.h"
#include "src/nav/agent_dynamics.h"
#include "src/nav/navmesh.h"
#include "tests/nav/test_scenes.h"

namespace bn {
namespace {

constexpr float kPi = 3.14159265358979323846f;

std::shared_ptr<NavMesh> Build(const SceneMesh& mesh) {
  auto nav = NavMesh::Build(mesh, NavMeshSettings());
  EXPECT_TRUE(nav.ok()) << nav.status().ToString();
  return *nav;
}

// 2-D distance from p to the segment a-b.
float DistToSegment2D(const Vec3f& p, const Vec3f& a, const Vec3f& b) {
  const float dx = b.x - a.x, dz = b.z - a.z;
  const float len2 = dx * dx + dz * dz;
  float t = len2 > 0 ? ((p.x - a.x) * dx + (p.z - a.z) * dz) / len2 : 0.f;
  t = std::fmin(1.f, std::fmax(0.f, t));
  return std::hypot(p.x - (a.x + t * dx), p.z - (a.z + t * dz));
}

TEST(TryStep, OpenFloorReachesTheTargetExactly) {
  auto nav = Build(test::FloorScene());
  const Vec3f from = *nav->Snap({3, 0, 3});
  const Vec3f to = from + Vec3f{0.1f, 0, -0.23f};
  const StepResult r = nav->TryStep(from, to);
  EXPECT_FALSE(r.collided);
  EXPECT_EQ(r.position.x, to.x);
  EXPECT_EQ(r.position.z, to.z);
  EXPECT_NEAR(r.position.y, from.y, 1e-3f);
}

TEST(TryStep, DiagonalMoveIntoAWallStopsAtTheWallWithoutSliding) {
  auto nav = Build(test::TwoRoomScene());
  const Vec3f from = *nav->Snap({4.55f, 0, 1.0f});
  // 45 degrees towards +x, +z: the walkable edge is at x ~ 4.7 (wall face 4.9 minus 0.2 m erosion).
  const Vec3f to = from + Vec3f{0.5f, 0, 0.5f};
  const StepResult r = nav->TryStep(from, to);
  EXPECT_TRUE(r.collided);
  // It stays on the segment from -> to (no sliding along the wall) ...
  EXPECT_LT(DistToSegment2D(r.position, from, to), 1e-3f);
  // ... and stops at the wall: moved ~0.15 in x and the same in z.
  EXPECT_NEAR(r.position.x, 4.7f, 0.06f);
  EXPECT_NEAR(r.position.z - from.z, r.position.x - from.x, 1e-3f);
  EXPECT_TRUE(nav->IsNavigable(r.position));
  // A sliding filter would have carried it to z = 1.5 along the wall.
  EXPECT_LT(r.position.z, 1.3f);
}

TEST(TryStep, HeadOnIntoAWallAgainDoesNotMove) {
  auto nav = Build(test::TwoRoomScene());
  const Vec3f from = *nav->Snap({4.55f, 0, 1.0f});
  const StepResult first = nav->TryStep(from, from + Vec3f{0.25f, 0, 0});
  ASSERT_TRUE(first.collided);
  const StepResult second = nav->TryStep(first.position, first.position + Vec3f{0.25f, 0, 0});
  EXPECT_TRUE(second.collided);
  EXPECT_LT(Distance(second.position, first.position), 1e-3f);
  // Moving away from the wall afterwards is free.
  const StepResult back = nav->TryStep(first.position, first.position + Vec3f{-0.25f, 0, 0});
  EXPECT_FALSE(back.collided);
}

TEST(TryStep, WalkingThroughTheDoorIsFree) {
  auto nav = Build(test::TwoRoomScene());
  Vec3f p = *nav->Snap({4.0f, 0, 3.0f});
  for (int i = 0; i < 8; ++i) {
    const StepResult r = nav->TryStep(p, p + Vec3f{0.25f, 0, 0});
    ASSERT_FALSE(r.collided) << "step " << i << " at x=" << p.x;
    p = r.position;
  }
  EXPECT_NEAR(p.x, 6.0f, 1e-4f);
}

TEST(TryStep, TargetOnAnotherIslandRefusesTheMove) {
  auto nav = Build(test::TwoFloorScene());
  const Vec3f from = *nav->Snap({3.7f, 0, 2});
  const Vec3f to{6.5f, 0, 2};  // projects onto the other floor
  const StepResult r = nav->TryStep(from, to);
  EXPECT_TRUE(r.collided);
  EXPECT_EQ(r.position, from);
}

TEST(TryStep, PointsOffTheNavmeshAreReturnedUnchanged) {
  auto nav = Build(test::FloorScene());
  const Vec3f far{40, 0, 40};
  const StepResult r = nav->TryStep(far, far + Vec3f{0.25f, 0, 0});
  EXPECT_EQ(r.position, far);
  EXPECT_TRUE(r.collided);
}

// Property: random moves never leave the navmesh or the start island and never slide off the segment.
TEST(TryStep, RandomMovesStayOnTheNavmeshAndOnTheSegment) {
  auto nav = Build(test::HouseScene());
  int collisions = 0;
  const int kWalkers = 40, kSteps = 150;
  for (int w = 0; w < kWalkers; ++w) {
    CounterRng rng(17, static_cast<uint64_t>(w), 0);
    Vec3f p = *nav->RandomNavigablePoint(rng);
    const int island = nav->IslandId(p);
    for (int s = 0; s < kSteps; ++s) {
      const float angle = static_cast<float>(rng.Uniform(0, 2 * kPi));
      const float len = static_cast<float>(rng.Uniform(0.05, 0.6));
      const Vec3f to = p + Vec3f{std::cos(angle) * len, 0, std::sin(angle) * len};
      const StepResult r = nav->TryStep(p, to);
      ASSERT_TRUE(nav->IsNavigable(r.position)) << "walker " << w << " step " << s;
      ASSERT_EQ(nav->IslandId(r.position), island);
      ASSERT_LT(DistToSegment2D(r.position, p, to), 2e-3f);
      const float moved = Distance(Vec3f{r.position.x, 0, r.position.z}, Vec3f{p.x, 0, p.z});
      ASSERT_LE(moved, len + 1e-3f);
      if (!r.collided) {
        ASSERT_NEAR(moved, len, 2e-3f);
      }
      collisions += r.collided ? 1 : 0;
      p = r.position;
    }
  }
  EXPECT_GT(collisions, 0);  // the house has walls to hit
  EXPECT_LT(collisions, kWalkers * kSteps / 2);
}

TEST(AgentDynamics, ForwardFollowsHabitatsYawConvention) {
  auto nav = Build(test::FloorScene());
  const Vec3f start = *nav->Snap({5, 0, 5});
  const DynamicsConfig cfg;
  bool collided = true;
  AgentPose p = StepAgent(*nav, {start, 0.f}, Action::kMoveForward, cfg, &collided);
  EXPECT_FALSE(collided);
  EXPECT_NEAR(p.position.z, start.z - 0.25f, 1e-5f);  // yaw 0 faces -z
  EXPECT_NEAR(p.position.x, start.x, 1e-5f);
  p = StepAgent(*nav, {start, kPi / 2}, Action::kMoveForward, cfg);
  EXPECT_NEAR(p.position.x, start.x - 0.25f, 1e-5f);  // +90 deg (a left turn) faces -x
  DynamicsConfig longer;
  longer.forward_step_m = 0.4f;
  p = StepAgent(*nav, {start, 0.f}, Action::kMoveForward, longer);
  EXPECT_NEAR(p.position.z, start.z - 0.4f, 1e-5f);
}

TEST(AgentDynamics, TurnsChangeYawOnlyAndTwelveMakeAFullCircle) {
  auto nav = Build(test::FloorScene());
  const AgentPose start{*nav->Snap({5, 0, 5}), 0.3f};
  const DynamicsConfig cfg;
  AgentPose left = StepAgent(*nav, start, Action::kTurnLeft, cfg);
  EXPECT_NEAR(left.yaw_rad, 0.3f + kPi / 6, 1e-6f);
  EXPECT_NEAR(Distance(left.position, start.position), 0.f, 1e-4f);
  AgentPose right = StepAgent(*nav, start, Action::kTurnRight, cfg);
  EXPECT_NEAR(right.yaw_rad, 0.3f - kPi / 6, 1e-6f);
  AgentPose p = start;
  for (int i = 0; i < 12; ++i) {
    p = StepAgent(*nav, p, Action::kTurnLeft, cfg);
    EXPECT_GE(p.yaw_rad, -kPi);
    EXPECT_LT(p.yaw_rad, kPi);
  }
  EXPECT_NEAR(p.yaw_rad, start.yaw_rad, 1e-5f);
  bool collided = true;
  const AgentPose stop = StepAgent(*nav, start, Action::kStop, cfg, &collided);
  EXPECT_FALSE(collided);
  EXPECT_EQ(stop.position, start.position);
  EXPECT_EQ(stop.yaw_rad, start.yaw_rad);
  DynamicsConfig wide;
  wide.turn_angle_deg = 45;
  p = start;
  for (int i = 0; i < 8; ++i) p = StepAgent(*nav, p, Action::kTurnRight, wide);
  EXPECT_NEAR(p.yaw_rad, start.yaw_rad, 1e-5f);
}

TEST(AgentDynamics, WrapYawStaysInRange) {
  EXPECT_NEAR(WrapYaw(3 * kPi), -kPi, 1e-5f);
  EXPECT_NEAR(WrapYaw(-kPi / 2 - 4 * kPi), -kPi / 2, 1e-5f);
  EXPECT_NEAR(WrapYaw(0.5f), 0.5f, 1e-7f);
  for (float y = -20; y < 20; y += 0.37f) {
    const float w = WrapYaw(y);
    EXPECT_GE(w, -kPi);
    EXPECT_LT(w, kPi);
    EXPECT_NEAR(std::sin(w), std::sin(y), 1e-4f);
    EXPECT_NEAR(std::cos(w), std::cos(y), 1e-4f);
  }
}

TEST(AgentDynamics, InvalidConfigIsRejected) {
  DynamicsConfig c;
  c.forward_step_m = 0;
  EXPECT_FALSE(ValidateDynamicsConfig(c, "cfg.yaml").ok());
  c = DynamicsConfig();
  c.turn_angle_deg = -10;
  const Status s = ValidateDynamicsConfig(c, "cfg.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("turn_angle_deg"), std::string::npos);
  EXPECT_TRUE(ValidateDynamicsConfig(DynamicsConfig(), "cfg.yaml").ok());
}

// Every slot steps in parallel; the trajectories equal the sequential ones bit for bit.
TEST(AgentDynamics, ParallelSlotsMatchSequential) {
  auto nav = Build(test::HouseScene());
  const size_t slots = 64;
  const int steps = 120;
  auto simulate = [&](int threads) {
    ThreadLimit limit(threads);
    std::vector<AgentPose> poses(slots);
    std::vector<int> collisions(slots, 0);
    for (size_t i = 0; i < slots; ++i) {
      CounterRng rng(23, i, 0);
      poses[i] = {*nav->RandomNavigablePoint(rng), static_cast<float>(rng.Uniform(-kPi, kPi))};
    }
    for (int s = 0; s < steps; ++s) {
      ParallelFor(slots, [&](size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i) {
          CounterRng rng(29, i, static_cast<uint64_t>(s));
          const uint32_t r = rng.UniformInt(10);
          const Action a = r < 6 ? Action::kMoveForward : (r < 8 ? Action::kTurnLeft : Action::kTurnRight);
          bool hit = false;
          poses[i] = StepAgent(*nav, poses[i], a, DynamicsConfig(), &hit);
          collisions[i] += hit;
        }
      });
    }
    return std::make_pair(poses, collisions);
  };
  const auto one = simulate(1), two = simulate(2);
  for (size_t i = 0; i < slots; ++i) {
    EXPECT_EQ(one.first[i].position, two.first[i].position);
    EXPECT_EQ(one.first[i].yaw_rad, two.first[i].yaw_rad);
    EXPECT_EQ(one.second[i], two.second[i]);
  }
}

}  // namespace
}  // namespace bn
