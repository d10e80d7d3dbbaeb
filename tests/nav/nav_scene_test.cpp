// Navmeshes of the real habitat-sim test scenes, loaded through the scene loader (Habitat's up-axis and
// stage-config scale applied). Kept in their own binary so nav_tests never depends on the scene module.
#include <gtest/gtest.h>

#include <filesystem>

#include "src/core/rng.h"
#include "src/nav/greedy_follower.h"
#include "src/nav/navmesh.h"
#include "src/scene/scene_loader.h"

namespace bn {
namespace {

std::string ScenePath(const std::string& name) {
  return std::string(BN_SHARED_DIR) + "/data/third_party/habitat-sim/scenes/" + name;
}

std::shared_ptr<NavMesh> BuildScene(const std::string& name) {
  auto mesh = LoadScene(ScenePath(name));
  EXPECT_TRUE(mesh.ok()) << mesh.status().ToString();
  if (!mesh.ok()) return nullptr;
  auto nav = NavMesh::Build(*mesh, NavMeshSettings());
  EXPECT_TRUE(nav.ok()) << nav.status().ToString();
  return nav.ok() ? *nav : nullptr;
}

void CheckQueries(const NavMesh& nav, uint64_t seed) {
  int reachable = 0;
  for (uint64_t k = 0; k < 100; ++k) {
    CounterRng rng(seed, k, 0);
    const Vec3f a = *nav.RandomNavigablePoint(rng), b = *nav.RandomNavigablePoint(rng);
    ASSERT_TRUE(nav.IsNavigable(a));
    const float d = nav.GeodesicDistance(a, b);
    if (std::isfinite(d)) {
      ++reachable;
      EXPECT_GE(d, Distance(a, b) - 1e-4f);
    } else {
      EXPECT_NE(nav.IslandId(a), nav.IslandId(b));
    }
    const StepResult s = nav.TryStep(a, a + Vec3f{0.2f, 0, 0.15f});
    EXPECT_TRUE(nav.IsNavigable(s.position));
    EXPECT_EQ(nav.IslandId(s.position), nav.IslandId(a));
  }
  EXPECT_GT(reachable, 10);
}

TEST(NavMeshRealScene, SimpleRoom) {
  auto nav = BuildScene("simple_room.glb");
  ASSERT_TRUE(nav);
  // The room's floor slab is about 10.5 x 10.9 m; the table and box take some of it.
  EXPECT_GT(nav->NavigableArea(), 50.f);
  EXPECT_LT(nav->NavigableArea(), 115.f);
  CheckQueries(*nav, 1);
  // Save/load round trip on a real scene.
  std::filesystem::create_directories(BN_TEST_TMP);
  const std::string path = std::string(BN_TEST_TMP) + "/simple_room.navmesh";
  ASSERT_TRUE(nav->Save(path).ok());
  auto back = NavMesh::Load(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ((*back)->Serialize(), nav->Serialize());
}

TEST(NavMeshRealScene, UnevenFloorIsWalkableAndTheFollowerCrossesIt) {
  auto nav = BuildScene("stage_floor1.glb");
  ASSERT_TRUE(nav);
  const Aabb b = nav->bounds();
  EXPECT_GT(b.max.x - b.min.x, 30.f);  // scaled by 2 by its stage config: about 40 m across
  EXPECT_GT(b.max.y - b.min.y, 0.3f);  // not flat
  CheckQueries(*nav, 2);
  const int island = nav->IslandId({0, 0, 0});
  ASSERT_GE(island, 0);
  int reached = 0;
  for (uint64_t k = 0; k < 5; ++k) {
    CounterRng rng(3, k, 0);
    const Vec3f start = *nav->RandomNavigablePoint(rng, island), goal = *nav->RandomNavigablePoint(rng, island);
    const FollowerPath path = FindFollowerPath(*nav, GreedyFollowerConfig(), {start, 0.f}, &goal, 1);
    if (path.status == FollowerStatus::kOk) {
      ++reached;
      EXPECT_LT(nav->GeodesicDistance(path.end_pose.position, goal), 0.25f);
    }
  }
  EXPECT_GE(reached, 4);
}

}  // namespace
}  // namespace bn
