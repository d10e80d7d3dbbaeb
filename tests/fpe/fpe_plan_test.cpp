// MakeFpePlan on hand-made maps: a 4 x 4 m room with walls, a doorway on the +y wall and unknown space
// beyond. Checks the branch logic of get_objnav_affordance_map (normal / approach / failure / fallback), what
// each plan records for the empty-AVM rate (§8), the A* quirk of V = 1 targets, and the paper switches.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "src/sim/fpe_map.h"
#include "src/sim/fpe_plan.h"

namespace bn {
namespace {

namespace k = bn::kernels;

constexpr float kFloorH = -0.88f;

struct RoomOptions {
  bool door = true;
  bool target = false;          // goal-object cells inside the room at (1.5, -1.5)
  bool target_outside = false;  // goal-object cells beyond the east wall, > 0.1 m from any navigable cell
  bool navigable = true;
};

RoomOptions Options(bool door, bool target, bool target_outside, bool navigable) {
  return RoomOptions{door, target, target_outside, navigable};
}

FpeEpisodeMap Room(const RoomOptions& o) {
  FpeEpisodeMap m;
  m.fine = {-2.5, -2.5, 0.05, 100, 100};
  const size_t n = m.fine.cell_count();
  m.obstacle_min_h.assign(n, std::numeric_limits<float>::infinity());
  m.nav_h.assign(n, std::numeric_limits<float>::quiet_NaN());
  m.nav_count.assign(n, 0);
  m.explored.assign(n, 0);
  m.traj_h.assign(n, std::numeric_limits<float>::quiet_NaN());
  m.target.assign(n, 0);
  for (int32_t iy = 0; iy < m.fine.height; ++iy) {
    for (int32_t ix = 0; ix < m.fine.width; ++ix) {
      const double x = m.fine.CenterX(ix), y = m.fine.CenterY(iy);
      const size_t i = static_cast<size_t>(iy) * m.fine.width + ix;
      const bool inside = std::abs(x) < 2.0 && std::abs(y) < 2.0;
      const bool wall = !inside && std::abs(x) < 2.1 && std::abs(y) < 2.1;
      const bool doorway = o.door && y > 0 && std::abs(x) < 0.4;
      if (inside && o.navigable) {
        m.nav_h[i] = kFloorH;
        m.nav_count[i] = 1;
        m.explored[i] = 1;
      }
      if (wall && !doorway) {
        m.obstacle_min_h[i] = -0.7f;
        m.explored[i] = 1;
      }
      if (o.target && std::abs(x - 1.5) < 0.06 && std::abs(y + 1.5) < 0.06) m.target[i] = 1;
      if (o.target_outside && x > 2.25 && x < 2.35 && std::abs(y + 1.5) < 0.06) m.target[i] = 1;
    }
  }
  // The agent stood at (0, -1.5), camera height 0.
  m.traj_h[static_cast<size_t>(m.fine.CellY(-1.5)) * m.fine.width + m.fine.CellX(0.0)] = 0.0f;
  return m;
}

FpePlanRequest At(double x, double y, bool found = false, bool failed = false) {
  FpePlanRequest r;
  r.camera_x_m = x;
  r.camera_y_m = y;
  r.found_goal = found;
  r.failed_mode = failed;
  return r;
}

TEST(FpePlan, NormalPlanTargetsTheDoorwayFrontier) {
  const FpeEpisodeMap m = Room({});
  FpePlanScratch s;
  FpePlanResult r;
  MakeFpePlan({}, m, At(0, -1.5), &s, nullptr, &r);
  EXPECT_EQ(r.kind, FpePlanKind::kNormal);
  EXPECT_FALSE(r.fell_back);
  EXPECT_FALSE(r.found_goal);
  EXPECT_TRUE(r.non_empty_action_map);
  EXPECT_GT(r.frontier_points, 0u);
  ASSERT_TRUE(r.has_target);
  // The only frontier is the doorway; FPE's best point is next to it, its value at most 2/3 (S = 0).
  EXPECT_GT(r.target.y, 1.6);
  EXPECT_LT(std::abs(r.target.x), 0.5);
  EXPECT_GT(r.target_value, 0.1f);
  EXPECT_LE(r.target_value, 2.0f / 3.0f + 1e-6f);
  // A* runs from the agent's cell, and the waypoint is path[4].
  ASSERT_GE(r.path.size(), 5u);
  EXPECT_LT(std::hypot(r.path.front().x - 0.0, r.path.front().y + 1.5), 0.3);
  EXPECT_LT(std::hypot(r.path.back().x - r.target.x, r.path.back().y - r.target.y), 0.3);
  EXPECT_EQ(r.waypoint.x, r.path[4].x);
  EXPECT_EQ(r.waypoint.y, r.path[4].y);
  // The planning grid handed to the map controller covers the navigable box at 0.2 m.
  EXPECT_DOUBLE_EQ(r.plan_grid.resolution_m, 0.2);
  EXPECT_EQ(r.plan_weights.size(), r.plan_grid.cell_count());
}

TEST(FpePlan, ApproachPlanGoesStraightToTheObjectAndRecordsAnEmptyMap) {
  const FpeEpisodeMap m = Room(Options(true, true, false, true));
  FpePlanScratch s;
  FpePlanResult r;
  MakeFpePlan({}, m, At(0, -1.5, /*found=*/true), &s, nullptr, &r);
  EXPECT_EQ(r.kind, FpePlanKind::kApproach);
  EXPECT_FALSE(r.fell_back);
  EXPECT_TRUE(r.found_goal);
  EXPECT_FALSE(r.non_empty_action_map);  // complete_flag plans record False: they count as empty
  ASSERT_TRUE(r.has_target);
  EXPECT_LT(std::hypot(r.target.x - 1.5, r.target.y + 1.5), 0.1 + 0.05);
  // V(p*) = 1: its cell weighs int(0) = 0, unwalkable, so A* finds nothing and the waypoint is p* itself.
  EXPECT_FLOAT_EQ(r.target_value, 1.0f);
  EXPECT_TRUE(r.path.empty());
  EXPECT_EQ(r.waypoint.x, r.target.x);
  EXPECT_EQ(r.waypoint.y, r.target.y);
}

TEST(FpePlan, ApproachWithoutANearbyNavigablePointFallsBackAndForgetsTheGoal) {
  const FpeEpisodeMap m = Room(Options(true, false, true, true));
  FpePlanScratch s;
  FpePlanResult r;
  MakeFpePlan({}, m, At(0, -1.5, /*found=*/true), &s, nullptr, &r);
  EXPECT_TRUE(r.fell_back);
  EXPECT_FALSE(r.found_goal);
  EXPECT_EQ(r.kind, FpePlanKind::kApproach);  // the branch the plan started in
  EXPECT_TRUE(r.non_empty_action_map);        // the fallback's (normal) action map is what gets recorded
  ASSERT_TRUE(r.has_target);
  // The fallback keeps the landmark: S with the 1.5 m radius adds up to 1/3 near the object, so the target
  // value can exceed FPE's usual 2/3 bound only there.
  FpePlanResult plain;
  MakeFpePlan({}, m, At(0, -1.5), &s, nullptr, &plain);
  EXPECT_FALSE(plain.fell_back);
  EXPECT_GE(r.target_value, plain.target_value);
}

TEST(FpePlan, FailureModeUsesTheClippedActionMapOnly) {
  const FpeEpisodeMap m = Room({});
  FpePlanScratch s;
  FpePlanResult r;
  MakeFpePlan({}, m, At(0, -1.5, false, /*failed=*/true), &s, nullptr, &r);
  EXPECT_EQ(r.kind, FpePlanKind::kFailure);
  EXPECT_TRUE(r.non_empty_action_map);
  // clip(A, 0.1, 1): the best value is A = 1 at a frontier point, so the goal cell is unwalkable again.
  EXPECT_FLOAT_EQ(r.target_value, 1.0f);
  EXPECT_GT(r.target.y, 1.6);
  EXPECT_TRUE(r.path.empty());
}

TEST(FpePlan, EnclosedRoomHasNoFrontierAndRecordsAnEmptyActionMap) {
  const FpeEpisodeMap m = Room(Options(false, false, false, true));
  FpePlanScratch s;
  FpePlanResult r;
  MakeFpePlan({}, m, At(0, -1.5), &s, nullptr, &r);
  EXPECT_EQ(r.frontier_points, 0u);
  EXPECT_FALSE(r.non_empty_action_map);
  ASSERT_TRUE(r.has_target);
  // V = clip(H / 3): the unmasked point farthest from the trajectory, in the far half of the room.
  EXPECT_GE(r.target_value, 0.1f);
  EXPECT_GT(r.target.y, 0.5);
}

TEST(FpePlan, NothingNavigableGivesNoTarget) {
  const FpeEpisodeMap m = Room(Options(true, false, false, false));
  FpePlanScratch s;
  FpePlanResult r;
  MakeFpePlan({}, m, At(0, -1.5, true), &s, nullptr, &r);
  EXPECT_EQ(r.kind, FpePlanKind::kNoNavigable);
  EXPECT_FALSE(r.has_target);
  EXPECT_FALSE(r.found_goal);
  EXPECT_FALSE(r.non_empty_action_map);
  EXPECT_EQ(r.waypoint.x, 0.0);
  EXPECT_EQ(r.waypoint.y, -1.5);
}

TEST(FpePlan, PaperSwitchesStillTargetTheDoorway) {
  const FpeEpisodeMap m = Room({});
  FpePlanParams p;
  p.frontier = k::FrontierRule::kPaperExploredUnknown;
  p.normalization = k::Normalization::kPaperMax;
  p.fusion = FpeFusion::kPaperSum;
  FpePlanScratch s;
  FpePlanResult r;
  MakeFpePlan(p, m, At(0, -1.5), &s, nullptr, &r);
  EXPECT_GT(r.frontier_points, 0u);
  EXPECT_TRUE(r.non_empty_action_map);
  EXPECT_GT(r.target.y, 1.6);
  // A + H without the /3: values above the code's 2/3 bound.
  EXPECT_GT(r.target_value, 2.0f / 3.0f);
}

// policy.fusion = paper sums maps without a clip, so values near the doorway frontier exceed 1. With the
// code's int(100 (1 - V)) weights those cells (p* among them) would be unwalkable and A* would return no
// path; the paper's cost is 1 - V / max V with every weight >= 1, so the path runs from the agent to p*.
TEST(FpePlan, PaperFusionKeepsHighValueCellsWalkable) {
  const FpeEpisodeMap m = Room({});
  FpePlanParams p;
  p.fusion = FpeFusion::kPaperSum;
  FpePlanScratch s;
  FpePlanResult r;
  MakeFpePlan(p, m, At(0, -1.5), &s, nullptr, &r);
  ASSERT_TRUE(r.has_target);
  EXPECT_GT(r.target_value, 1.0f);
  ASSERT_GE(r.path.size(), 5u);
  EXPECT_LT(std::hypot(r.path.front().x - 0.0, r.path.front().y + 1.5), 0.3);
  EXPECT_LT(std::hypot(r.path.back().x - r.target.x, r.path.back().y - r.target.y), 0.3);
  EXPECT_EQ(r.waypoint.x, r.path[4].x);
  for (int32_t w : r.plan_weights) EXPECT_GE(w, 1);
  // The code's fusion keeps its quirks: V <= 1, so the same plan still finds its path there.
  FpePlanResult code;
  MakeFpePlan({}, m, At(0, -1.5), &s, nullptr, &code);
  EXPECT_FALSE(code.path.empty());
  EXPECT_LT(std::hypot(code.target.x - r.target.x, code.target.y - r.target.y), 0.3);
}

TEST(FpePlan, ScratchReuseDoesNotChangeResults) {
  // One scratch across differently sized maps and branches gives the same plans as fresh scratch.
  FpePlanScratch shared;
  const FpeEpisodeMap a = Room({}), b = Room(Options(true, true, false, true));
  FpePlanResult r1, r2, fresh;
  MakeFpePlan({}, b, At(0, -1.5, true), &shared, nullptr, &r1);
  MakeFpePlan({}, a, At(0, -1.5), &shared, nullptr, &r2);
  FpePlanScratch s;
  MakeFpePlan({}, a, At(0, -1.5), &s, nullptr, &fresh);
  EXPECT_EQ(r2.target.x, fresh.target.x);
  EXPECT_EQ(r2.target.y, fresh.target.y);
  EXPECT_EQ(r2.target_value, fresh.target_value);
  ASSERT_EQ(r2.path.size(), fresh.path.size());
  for (size_t i = 0; i < r2.path.size(); ++i) EXPECT_EQ(r2.path[i].x, fresh.path[i].x);
}

}  // namespace
}  // namespace bn

namespace bn {
namespace {

// policy.value_maps.*: FuseNormalPlan against the fusion written out by hand, map by map.
TEST(FpeValueMapSwitches, EachSwitchDropsItsPart) {
  const std::vector<float> S = {0.9f, 0.0f, 0.3f, 0.0f}, A = {0.6f, 0.0f, 0.9f, 0.2f}, H = {0.3f, 0.1f, 0.6f, 0.9f},
                           I = {0.0f, 0.6f, 0.3f, 0.0f};
  const std::vector<uint8_t> blocked = {0, 0, 0, 1};
  auto fuse = [&](const FpePlanParams& p, bool with_i, bool* non_empty) {
    std::vector<float> v(4);
    *non_empty =
        FuseNormalPlan(p, S, A, H, with_i ? k::Span<const float>(I) : k::Span<const float>(), blocked, with_i, v);
    return v;
  };
  auto clip = [](float x) { return std::min(std::max(x, 0.1f), 1.0f); };
  bool ne = false;
  FpePlanParams p;
  std::vector<float> v = fuse(p, false, &ne);
  EXPECT_TRUE(ne);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(v[i], clip((S[i] + A[i] + H[i]) / 3)) << i;
  EXPECT_EQ(v[3], 0.0f);  // masked
  v = fuse(p, true, &ne);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(v[i], clip((S[i] + A[i] + I[i] + H[i]) / 4)) << i;

  p.maps.trajectory = false;  // the paper's LFG: (S + A) / 3
  v = fuse(p, false, &ne);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(v[i], clip((S[i] + A[i]) / 3)) << i;
  p.maps.active_divisor = true;  // (S + A) / 2
  v = fuse(p, false, &ne);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(v[i], clip((S[i] + A[i]) / 2)) << i;

  p = FpePlanParams{};
  p.maps.semantic = false;
  p.maps.intuition = false;
  v = fuse(p, true, &ne);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(v[i], clip((A[i] + H[i]) / 4)) << i;

  p = FpePlanParams{};
  p.maps.action = false;  // no action preference: recorded as an empty AVM
  v = fuse(p, false, &ne);
  EXPECT_FALSE(ne);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(v[i], clip((S[i] + H[i]) / 3)) << i;

  p = FpePlanParams{};
  p.maps.clip = false;
  p.maps.obstacle_mask = false;
  v = fuse(p, false, &ne);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(v[i], (S[i] + A[i] + H[i]) / 3) << i;  // unclipped, unmasked

  p = FpePlanParams{};
  p.fusion = FpeFusion::kPaperSum;
  p.maps.active_divisor = true;  // the paper's sum has no divisor to change
  v = fuse(p, false, &ne);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(v[i], S[i] + A[i] + H[i]) << i;
}

// FPE without its trajectory map targets the frontier by proximity alone, and without the action map it has
// no frontier preference (the plan records an empty AVM and heads away from the trajectory).
TEST(FpeValueMapSwitches, FpePlanWithoutTrajectoryOrAction) {
  const FpeEpisodeMap m = Room({});
  FpePlanScratch s;
  FpePlanResult full, no_h, no_a;
  MakeFpePlan({}, m, At(0, -1.5), &s, nullptr, &full);
  FpePlanParams p;
  p.maps.trajectory = false;
  MakeFpePlan(p, m, At(0, -1.5), &s, nullptr, &no_h);
  EXPECT_TRUE(no_h.non_empty_action_map);
  EXPECT_GT(no_h.target.y, 1.6);                    // still the doorway frontier
  EXPECT_FLOAT_EQ(no_h.target_value, 1.0f / 3.0f);  // max A = 1 at a frontier point, / 3
  p = FpePlanParams{};
  p.maps.action = false;
  MakeFpePlan(p, m, At(0, -1.5), &s, nullptr, &no_a);
  EXPECT_FALSE(no_a.non_empty_action_map);
  EXPECT_GT(full.target_value, no_h.target_value);
}

}  // namespace
}  // namespace bn
