#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "src/core/parallel.h"
#include "src/core/rng.h"
#include "src/nav/navmesh.h"
#include "tests/common/error_cases.h"
#include "tests/nav/test_scenes.h"

namespace bn {
namespace {

std::shared_ptr<NavMesh> BuildOrDie(const SceneMesh& mesh, const NavMeshSettings& s = NavMeshSettings()) {
  auto nav = NavMesh::Build(mesh, s);
  EXPECT_TRUE(nav.ok()) << nav.status().ToString();
  return nav.ok() ? *nav : nullptr;
}

TEST(NavMeshBuild, FloorPlaneIsErodedByTheAgentRadius) {
  auto nav = BuildOrDie(test::FloorScene());
  ASSERT_TRUE(nav);
  const NavMeshStats st = nav->Stats();
  EXPECT_EQ(st.num_tiles, 1);
  EXPECT_GT(st.num_polys, 0);
  EXPECT_EQ(nav->NumIslands(), 1);
  // The ledge filter drops the border cell (0.05 m) and erosion takes ceil(0.18 / 0.05) = 4 more cells,
  // 0.25 m on every side: (10 - 0.5)^2 = 90.25 m^2.
  EXPECT_NEAR(nav->NavigableArea(), 90.25f, 0.5f);
  const Aabb b = nav->bounds();
  EXPECT_NEAR(b.min.x, 0.f, 1e-4f);
  EXPECT_NEAR(b.max.z, 10.f, 1e-4f);
  EXPECT_TRUE(nav->settings_known());
}

TEST(NavMeshBuild, IsDeterministic) {
  auto a = BuildOrDie(test::HouseScene());
  auto b = BuildOrDie(test::HouseScene());
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->Serialize(), b->Serialize());
}

TEST(NavMeshBuild, NonWalkableTrianglesAreSolidButNeverWalkable) {
  SceneMesh scene = test::TwoFloorScene();  // floors [0, 4] x [0, 4] and [6, 10] x [0, 4]
  scene.triangle_non_walkable.assign(scene.NumTriangles(), 0);
  for (size_t t = 0; t < scene.NumTriangles(); ++t) {
    if (scene.vertices[scene.indices[3 * t]].x > 5) scene.triangle_non_walkable[t] = 1;
  }
  auto nav = BuildOrDie(scene);
  EXPECT_EQ(nav->NumIslands(), 1);
  EXPECT_FALSE(nav->IsNavigable({8, 0.2f, 2}));
  EXPECT_TRUE(nav->IsNavigable({2, 0.2f, 2}));
  EXPECT_NEAR(nav->NavigableArea(), 3.5f * 3.5f, 0.5f);  // the first floor only, less 0.25 m at each edge
}

// A scene and settings that Build must refuse, and what its error names.
struct BadBuild {
  std::string name;
  std::function<SceneMesh()> scene;
  NavMeshSettings settings;
  std::vector<std::string> message_has;
};

void PrintTo(const BadBuild& c, std::ostream* os) { *os << c.name; }

NavMeshSettings Settings(const std::function<void(NavMeshSettings&)>& change) {
  NavMeshSettings s;
  change(s);
  return s;
}

const BadBuild kBadBuilds[] = {
    {"SceneWithoutNavigableAreaIsAnError", test::SteepScene, NavMeshSettings(), {"no navigable area", "steep"}},
    {"FloorSmallerThanTheAgentIsAnError",
     [] {
       test::MeshBuilder b;
       b.Floor(0, 0, 0.3f, 0.3f);
       return b.Finish("tiny");
     },
     NavMeshSettings(),
     {"no navigable area"}},
    {"EmptyMeshIsAnError",
     [] {
       SceneMesh empty;
       empty.source_path = "empty.glb";
       return empty;
     },
     NavMeshSettings(),
     {"empty.glb"}},
    {"MoreThanSixVertsPerPolyIsAnError",
     test::FloorScene,
     Settings([](NavMeshSettings& s) { s.verts_per_poly = 9; }),
     {"verts_per_poly"}},
    {"InvalidSettingsAreRejected",
     test::FloorScene,
     Settings([](NavMeshSettings& s) { s.cell_height_m = 0; }),
     {"cell_height_m"}},
    {"OutOfRangeIndexIsAnError",
     [] {
       SceneMesh m = test::FloorScene();
       m.indices[4] = 99;
       return m;
     },
     NavMeshSettings(),
     {"index"}},
};

class NavMeshBuildBad : public ::testing::TestWithParam<BadBuild> {};

TEST_P(NavMeshBuildBad, IsRefused) {
  testing::ExpectErrorHas(NavMesh::Build(GetParam().scene(), GetParam().settings), GetParam().message_has);
}

INSTANTIATE_TEST_SUITE_P(NavMeshBuild, NavMeshBuildBad, ::testing::ValuesIn(kBadBuilds), testing::CaseName<BadBuild>);

TEST(NavMeshQuery, SnapAndIsNavigable) {
  auto nav = BuildOrDie(test::FloorScene());
  ASSERT_TRUE(nav);
  auto snapped = nav->Snap({5, 1.0f, 5});
  ASSERT_TRUE(snapped);
  EXPECT_NEAR(snapped->x, 5.f, 1e-5f);
  EXPECT_NEAR(snapped->z, 5.f, 1e-5f);
  EXPECT_NEAR(snapped->y, 0.f, 0.21f);  // within one cell height of the floor
  EXPECT_TRUE(nav->IsNavigable({5, 0, 5}));
  EXPECT_FALSE(nav->IsNavigable({5, snapped->y + 0.6f, 5}));       // more than 0.5 m above the surface
  EXPECT_TRUE(nav->IsNavigable({5, snapped->y + 0.6f, 5}, 1.0f));  // allowed with a larger y tolerance
  EXPECT_FALSE(nav->IsNavigable({0.05f, 0, 5}));                   // in the eroded border: projects 15 cm away
  auto border = nav->Snap({0.05f, 0, 5});
  ASSERT_TRUE(border);
  EXPECT_NEAR(border->x, 0.25f, 0.03f);
  EXPECT_FALSE(nav->Snap({20, 0, 20}).has_value());  // outside the {2, 4, 2} m search box
  EXPECT_EQ(nav->IslandId({20, 0, 20}), -1);
}

TEST(NavMeshQuery, GeodesicOnOpenFloorIsEuclidean) {
  auto nav = BuildOrDie(test::FloorScene());
  ASSERT_TRUE(nav);
  const Vec3f a = *nav->Snap({1, 0, 1}), b = *nav->Snap({8, 0, 9});
  EXPECT_NEAR(nav->GeodesicDistance(a, b), Distance(a, b), 1e-4f);
  EXPECT_EQ(nav->GeodesicDistance(a, a), 0.f);
  const std::vector<Vec3f> path = nav->StraightPath(a, b);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_EQ(path.front(), a);
  EXPECT_EQ(path.back(), b);
}

TEST(NavMeshQuery, DoorDetourIsLongerThanTheStraightLineByTheCornerPath) {
  auto nav = BuildOrDie(test::TwoRoomScene());
  ASSERT_TRUE(nav);
  ASSERT_EQ(nav->NumIslands(), 1);
  const Vec3f a = *nav->Snap({2, 0, 1}), b = *nav->Snap({8, 0, 1});
  const float d = nav->GeodesicDistance(a, b);
  // The path bends round the eroded door jambs at x = 4.9 - r, 5.1 + r and z = 2.5 + r, r = 0.2 m.
  const float r = 0.2f;
  const float leg = std::hypot(test::kWallX0 - r - 2.f, test::kDoorZ0 + r - 1.f);
  const float expected = 2 * leg + (test::kWallX1 - test::kWallX0 + 2 * r);
  EXPECT_NEAR(d, expected, 0.12f) << "expected about " << expected;
  EXPECT_GT(d, Distance(a, b) + 0.8f);
  const std::vector<Vec3f> path = nav->StraightPath(a, b);
  ASSERT_GE(path.size(), 4u);  // start, two door corners, end
  bool through_door = false;
  for (const Vec3f& p : path) {
    if (p.x > 4.5f && p.x < 5.5f) through_door |= p.z > test::kDoorZ0 && p.z < test::kDoorZ1;
  }
  EXPECT_TRUE(through_door);
  float length = 0;
  for (size_t i = 1; i < path.size(); ++i) length += Distance(path[i - 1], path[i]);
  EXPECT_FLOAT_EQ(length, d);
}

TEST(NavMeshQuery, BoxObstacleForcesAPathAroundIt) {
  auto nav = BuildOrDie(test::BoxObstacleScene());
  ASSERT_TRUE(nav);
  const Vec3f a = *nav->Snap({5, 0, 2}), b = *nav->Snap({5, 0, 8});
  const float d = nav->GeodesicDistance(a, b);
  // Around the corners of the box grown by 0.2 m: (5,2) -> (3.8,3.8) -> (3.8,6.2) -> (5,8).
  const float expected = 2 * std::hypot(1.2f, 1.8f) + 2.4f;
  EXPECT_NEAR(d, expected, 0.12f);
  // Three islands: the floor, the 2 x 2 m box top, and the floor inside the hollow box (2 m clearance),
  // the same artefact habitat navmeshes show inside closed furniture.
  EXPECT_EQ(nav->NumIslands(), 3);
  const int floor = nav->IslandId(a), top = nav->IslandId({5, 2.2f, 5}), inside = nav->IslandId({5, 0.2f, 5});
  EXPECT_NE(top, floor);
  EXPECT_NE(inside, floor);
  EXPECT_NE(inside, top);
  EXPECT_EQ(nav->GeodesicDistance(a, {5, 2.2f, 5}), INFINITY);
}

// Detour's A* picks the polygon corridor by edge-midpoint costs, so a->b and b->a may take different
// corridors (by up to ~15% in this house, in habitat as well); only the Euclidean bound is a property.
TEST(NavMeshQuery, GeodesicIsAtLeastEuclidean) {
  auto nav = BuildOrDie(test::HouseScene());
  ASSERT_TRUE(nav);
  const int main_island = nav->IslandId({4, 0, 4});
  ASSERT_GE(main_island, 0);
  int checked = 0;
  for (uint64_t k = 0; k < 300; ++k) {
    CounterRng rng(7, k, 0);
    const Vec3f a = *nav->RandomNavigablePoint(rng, main_island);
    const Vec3f b = *nav->RandomNavigablePoint(rng, main_island);
    const float ab = nav->GeodesicDistance(a, b);
    ASSERT_TRUE(std::isfinite(ab));
    EXPECT_GE(ab, Distance(a, b) - 1e-4f);
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST(NavMeshQuery, MultiGoalDistanceIsTheMinimumOfSingleGoalDistances) {
  auto nav = BuildOrDie(test::HouseScene());
  ASSERT_TRUE(nav);
  for (uint64_t k = 0; k < 60; ++k) {
    CounterRng rng(11, k, 0);
    const Vec3f start = *nav->RandomNavigablePoint(rng);
    std::vector<Vec3f> goals(1 + rng.UniformInt(25));
    for (Vec3f& g : goals) g = *nav->RandomNavigablePoint(rng);  // any island, so some are unreachable
    if (k % 5 == 0) goals.push_back({50, 0, 50});                // does not project: skipped
    float best = INFINITY;
    for (const Vec3f& g : goals) best = std::min(best, nav->GeodesicDistance(start, g));
    int closest = -2;
    const float multi = nav->GeodesicDistance(start, goals.data(), goals.size(), &closest);
    EXPECT_EQ(multi, best) << "case " << k;
    if (std::isfinite(best)) {
      ASSERT_GE(closest, 0);
      EXPECT_EQ(nav->GeodesicDistance(start, goals[closest]), best);
    } else {
      EXPECT_EQ(closest, -1);
    }
    const NavGoals prepared = nav->PrepareGoals(goals.data(), goals.size());
    EXPECT_EQ(nav->GeodesicDistance(start, prepared), best);
  }
}

TEST(NavMeshQuery, GoalProjectingToTheStartPointIsAtDistanceZero) {
  auto nav = BuildOrDie(test::FloorScene());
  ASSERT_TRUE(nav);
  const Vec3f a = *nav->Snap({3, 0, 3});
  const Vec3f above = {a.x, a.y + 1.0f, a.z};  // projects to the same navmesh point
  EXPECT_EQ(nav->GeodesicDistance(a, above), 0.f);
  const Vec3f goals[] = {{8, 0, 8}, above};
  int closest = -1;
  EXPECT_EQ(nav->GeodesicDistance(a, goals, 2, &closest), 0.f);
  EXPECT_EQ(closest, 1);
}

TEST(NavMeshQuery, DisconnectedFloorsAreDistinctIslands) {
  auto nav = BuildOrDie(test::TwoFloorScene());
  ASSERT_TRUE(nav);
  EXPECT_EQ(nav->NumIslands(), 2);
  const int ia = nav->IslandId({2, 0, 2}), ib = nav->IslandId({8, 0, 2});
  ASSERT_GE(ia, 0);
  ASSERT_GE(ib, 0);
  EXPECT_NE(ia, ib);
  EXPECT_EQ(nav->GeodesicDistance({2, 0, 2}, {8, 0, 2}), INFINITY);
  EXPECT_TRUE(nav->StraightPath({2, 0, 2}, {8, 0, 2}).empty());
  const Vec3f goals[] = {{8, 0, 2}, {3, 0, 3}};
  int closest = -1;
  EXPECT_NEAR(nav->GeodesicDistance({2, 0, 2}, goals, 2, &closest), std::sqrt(2.f), 1e-4f);
  EXPECT_EQ(closest, 1);
  // Each floor is 4 x 4 m eroded to 3.5 x 3.5 m: vertices up to ~1.75 * sqrt(2) from the centre.
  EXPECT_NEAR(nav->IslandRadius(ia), 1.75f * std::sqrt(2.f), 0.1f);
  EXPECT_NEAR(nav->NavigableArea(ia), 3.5f * 3.5f, 0.2f);
  EXPECT_NEAR(nav->NavigableArea(ia) + nav->NavigableArea(ib), nav->NavigableArea(), 1e-3f);
  EXPECT_EQ(nav->IslandRadius(7), 0.f);
  EXPECT_EQ(nav->NavigableArea(7), 0.f);
}

TEST(NavMeshQuery, DistanceToObstacleOnFloor) {
  auto nav = BuildOrDie(test::FloorScene());
  ASSERT_TRUE(nav);
  EXPECT_NEAR(nav->DistanceToObstacle({0.7f, 0, 5}, 2.0f), 0.5f, 0.06f);  // border at x ~ 0.2
  EXPECT_FLOAT_EQ(nav->DistanceToObstacle({5, 0, 5}, 0.22f), 0.22f);      // nothing within the radius
  EXPECT_EQ(nav->DistanceToObstacle({50, 0, 50}), INFINITY);
}

TEST(NavMeshQuery, RandomPointsAreNavigableDeterministicAndOnTheRequestedIsland) {
  auto nav = BuildOrDie(test::TwoFloorScene());
  ASSERT_TRUE(nav);
  int left = 0;
  for (uint64_t k = 0; k < 400; ++k) {
    CounterRng rng(3, k, 0);
    const int island = static_cast<int>(k % 2);
    const auto p = nav->RandomNavigablePoint(rng, island);
    ASSERT_TRUE(p);
    EXPECT_TRUE(nav->IsNavigable(*p));
    EXPECT_EQ(nav->IslandId(*p), island);
    CounterRng again(3, k, 0);
    EXPECT_EQ(*nav->RandomNavigablePoint(again, island), *p);
    CounterRng any(5, k, 0);
    left += nav->RandomNavigablePoint(any)->x < 5 ? 1 : 0;
  }
  EXPECT_NEAR(left / 400.0, 0.5, 0.08);  // both floors have the same area
  CounterRng rng(1, 1, 1);
  EXPECT_FALSE(nav->RandomNavigablePoint(rng, 5).has_value());
}

TEST(NavMeshQuery, RandomPointsAreUniformOverArea) {
  auto nav = BuildOrDie(test::FloorScene());
  ASSERT_TRUE(nav);
  int quadrant[4] = {0, 0, 0, 0};
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    CounterRng rng(9, static_cast<uint64_t>(k), 0);
    const Vec3f p = *nav->RandomNavigablePoint(rng);
    quadrant[(p.x < 5 ? 0 : 1) + (p.z < 5 ? 0 : 2)]++;
  }
  for (int q : quadrant) EXPECT_NEAR(q / double(n), 0.25, 0.03);
}

TEST(NavMeshQuery, TrianglesCoverTheNavigableArea) {
  auto nav = BuildOrDie(test::HouseScene());
  ASSERT_TRUE(nav);
  const NavMeshTriangles tris = nav->Triangles();
  ASSERT_EQ(tris.vertices.size(), tris.triangle_island.size() * 3);
  double area = 0;
  for (size_t t = 0; t < tris.triangle_island.size(); ++t) {
    const Vec3f& a = tris.vertices[3 * t];
    area += 0.5 * (tris.vertices[3 * t + 1] - a).Cross(tris.vertices[3 * t + 2] - a).Norm();
    EXPECT_GE(tris.triangle_island[t], 0);
    EXPECT_LT(tris.triangle_island[t], nav->NumIslands());
  }
  EXPECT_NEAR(area, nav->NavigableArea(), 1e-2);
}

// threads = 1 and threads = 2 must give bit-identical answers (one Detour query per worker).
TEST(NavMeshQuery, ResultsDoNotDependOnThreadCount) {
  auto nav = BuildOrDie(test::HouseScene());
  ASSERT_TRUE(nav);
  const size_t n = 3000;
  auto run = [&](int threads) {
    ThreadLimit limit(threads);
    std::vector<float> geo(n), obstacle(n);
    std::vector<Vec3f> step(n), snapped(n);
    std::vector<int> island(n);
    ParallelFor(
        n,
        [&](size_t begin, size_t end) {
          for (size_t i = begin; i < end; ++i) {
            CounterRng rng(21, i, 0);
            const Vec3f a = *nav->RandomNavigablePoint(rng);
            const Vec3f b = *nav->RandomNavigablePoint(rng);
            geo[i] = nav->GeodesicDistance(a, b);
            const Vec3f dir = Vec3f{static_cast<float>(rng.Uniform(-1, 1)), 0, static_cast<float>(rng.Uniform(-1, 1))};
            step[i] = nav->TryStep(a, a + dir * 0.5f).position;
            snapped[i] = nav->Snap(b + Vec3f{0, 0.3f, 0}).value_or(Vec3f{-1, -1, -1});
            island[i] = nav->IslandId(b);
            obstacle[i] = nav->DistanceToObstacle(a);
          }
        },
        16);
    return std::make_tuple(geo, step, snapped, island, obstacle);
  };
  const auto one = run(1);
  const auto two = run(2);
  EXPECT_TRUE(std::get<0>(one) == std::get<0>(two));
  EXPECT_TRUE(std::get<1>(one) == std::get<1>(two));
  EXPECT_TRUE(std::get<2>(one) == std::get<2>(two));
  EXPECT_TRUE(std::get<3>(one) == std::get<3>(two));
  EXPECT_TRUE(std::get<4>(one) == std::get<4>(two));
}

// Threads outside TBB's pool all report ThreadIndex() 0; the per-slot busy flag keeps them apart.
TEST(NavMeshQuery, PlainThreadsSharingAnIndexGetCorrectAnswers) {
  auto nav = BuildOrDie(test::HouseScene());
  ASSERT_TRUE(nav);
  const size_t n = 400;
  std::vector<Vec3f> a(n), b(n);
  std::vector<float> expected(n);
  for (size_t i = 0; i < n; ++i) {
    CounterRng rng(31, i, 0);
    a[i] = *nav->RandomNavigablePoint(rng);
    b[i] = *nav->RandomNavigablePoint(rng);
    expected[i] = nav->GeodesicDistance(a[i], b[i]);
  }
  std::vector<std::vector<float>> got(4, std::vector<float>(n));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 3; ++rep) {
        for (size_t i = 0; i < n; ++i) got[t][i] = nav->GeodesicDistance(a[i], b[i]);
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_TRUE(got[t] == expected) << "thread " << t;
}

}  // namespace
}  // namespace bn
