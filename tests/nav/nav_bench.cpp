// Navmesh micro-benchmarks on the 10 x 10 m four-room test house (tests/nav/test_scenes.cpp).
//   build-*/bin/nav_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <filesystem>
#include <vector>

#include "src/core/parallel.h"
#include "src/core/rng.h"
#include "src/nav/agent_dynamics.h"
#include "src/nav/greedy_follower.h"
#include "src/nav/navmesh.h"
#include "tests/nav/test_scenes.h"

namespace bn {
namespace {

const SceneMesh& HouseMesh() {
  static const SceneMesh mesh = test::HouseScene();
  return mesh;
}

const NavMesh& House() {
  static const std::shared_ptr<NavMesh> nav = *NavMesh::Build(HouseMesh(), NavMeshSettings());
  return *nav;
}

std::vector<Vec3f> Points(size_t n, uint64_t seed) {
  std::vector<Vec3f> p(n);
  const int floor = House().IslandId({4, 0, 4});
  for (size_t i = 0; i < n; ++i) {
    CounterRng rng(seed, i, 0);
    p[i] = *House().RandomNavigablePoint(rng, floor);
  }
  return p;
}

void BM_BuildHouse(benchmark::State& state) {
  for (auto _ : state) {
    auto nav = NavMesh::Build(HouseMesh(), NavMeshSettings());
    benchmark::DoNotOptimize(nav);
  }
}
BENCHMARK(BM_BuildHouse)->Unit(benchmark::kMillisecond);

void BM_LoadHouse(benchmark::State& state) {
  std::filesystem::create_directories(BN_TEST_TMP);
  const std::string path = std::string(BN_TEST_TMP) + "/bench_house.navmesh";
  (void)House().Save(path);
  for (auto _ : state) {
    auto nav = NavMesh::Load(path);
    benchmark::DoNotOptimize(nav);
  }
}
BENCHMARK(BM_LoadHouse)->Unit(benchmark::kMicrosecond);

void BM_GeodesicSingle(benchmark::State& state) {
  const std::vector<Vec3f> a = Points(1024, 1), b = Points(1024, 2);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(House().GeodesicDistance(a[i & 1023], b[i & 1023]));
    ++i;
  }
}
BENCHMARK(BM_GeodesicSingle)->Unit(benchmark::kMicrosecond);

// Distance to the nearest of N view points, goals prepared once per episode (the scoring stage's case).
void BM_GeodesicMultiPrepared(benchmark::State& state) {
  const std::vector<Vec3f> a = Points(1024, 3), goals = Points(static_cast<size_t>(state.range(0)), 4);
  const NavGoals prepared = House().PrepareGoals(goals.data(), goals.size());
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(House().GeodesicDistance(a[i++ & 1023], prepared));
}
BENCHMARK(BM_GeodesicMultiPrepared)->Arg(8)->Arg(64)->Unit(benchmark::kMicrosecond);

void BM_Snap(benchmark::State& state) {
  const std::vector<Vec3f> a = Points(1024, 5);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(House().Snap(a[i++ & 1023] + Vec3f{0, 0.3f, 0}));
}
BENCHMARK(BM_Snap);

void BM_StepAgentForward(benchmark::State& state) {
  const std::vector<Vec3f> a = Points(1024, 6);
  size_t i = 0;
  for (auto _ : state) {
    const AgentPose pose{a[i & 1023], static_cast<float>(i % 12) * 0.5236f};
    benchmark::DoNotOptimize(StepAgent(House(), pose, Action::kMoveForward, DynamicsConfig()));
    ++i;
  }
}
BENCHMARK(BM_StepAgentForward);

// All slots step at once through ParallelFor (the sim's move stage), per slot-step.
void BM_StepAgentBatch(benchmark::State& state) {
  const size_t slots = 256;
  const std::vector<Vec3f> a = Points(slots, 7);
  std::vector<AgentPose> poses(slots);
  for (size_t i = 0; i < slots; ++i) poses[i] = {a[i], static_cast<float>(i) * 0.7f};
  for (auto _ : state) {
    ParallelFor(slots, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) {
        poses[i] = StepAgent(House(), poses[i], i % 3 ? Action::kMoveForward : Action::kTurnLeft, DynamicsConfig());
      }
    });
  }
  state.SetItemsProcessed(state.iterations() * slots);
}
BENCHMARK(BM_StepAgentBatch)->UseRealTime();

void BM_FollowerNextAction(benchmark::State& state) {
  const std::vector<Vec3f> a = Points(256, 8), b = Points(256, 9);
  GreedyFollowerConfig cfg;
  cfg.goal_radius_m = 0.5f;
  size_t i = 0;
  for (auto _ : state) {
    GreedyFollower follower(House(), cfg);
    benchmark::DoNotOptimize(follower.NextAction({a[i & 255], 0.f}, b[i & 255]));
    ++i;
  }
}
BENCHMARK(BM_FollowerNextAction)->Unit(benchmark::kMicrosecond);

// ASPL's optimal action count for one episode (one goal).
void BM_FindFollowerPath(benchmark::State& state) {
  const std::vector<Vec3f> a = Points(64, 10), b = Points(64, 11);
  size_t i = 0, actions = 0;
  for (auto _ : state) {
    const FollowerPath p = FindFollowerPath(House(), GreedyFollowerConfig(), {a[i & 63], 0.f}, &b[i & 63], 1);
    actions += p.actions.size();
    ++i;
  }
  state.counters["actions_per_path"] = static_cast<double>(actions) / static_cast<double>(i);
}
BENCHMARK(BM_FindFollowerPath)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bn

BENCHMARK_MAIN();
