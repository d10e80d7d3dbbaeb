// The oracle (upper bound) and random (lower bound) policies.
#include <optional>

#include "src/core/parallel.h"
#include "src/core/rng.h"
#include "src/nav/greedy_follower.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/policy.h"

namespace bn {

namespace {

class OraclePolicy final : public Policy {
 public:
  explicit OraclePolicy(int num_slots) : followers_(static_cast<size_t>(num_slots)) {}

  std::string name() const override { return "oracle"; }
  bool privileged() const override { return true; }

  void Reset(int slot, const BatchSimulator& sim) override {
    GreedyFollowerConfig config;
    config.goal_radius_m = sim.config().success_distance_m;
    config.dynamics = sim.config().dynamics;
    followers_[slot].emplace(*sim.batch().scene[slot]->navmesh, config);
  }

  void Act(const BatchSimulator& sim, Action* actions) override {
    const EpisodeBatch& b = sim.batch();
    ParallelFor(static_cast<size_t>(b.num_slots), [&](size_t begin, size_t end) {
      for (size_t s = begin; s < end; ++s) {
        if (!sim.Running(static_cast<int>(s))) continue;
        // Follow the geodesically nearest view point found at reset (one target keeps each step to a few
        // geodesic queries); a follower error (unreachable or stuck) ends the episode with STOP.
        const Vec3f& goal = b.episode[s]->view_points[static_cast<size_t>(b.closest_view_point[s])];
        actions[s] = followers_[s]->NextAction(b.Pose(static_cast<int>(s)), goal).action;
      }
    });
  }

  PolicyEpisodeStats Stats(int) const override {
    PolicyEpisodeStats stats;
    stats.target_detected = true;  // it knows where the goal is from the start
    return stats;
  }

 private:
  std::vector<std::optional<GreedyFollower>> followers_;  // [N]
};

class RandomPolicy final : public Policy {
 public:
  RandomPolicy(int, uint64_t seed, bool allow_stop) : seed_(seed), allow_stop_(allow_stop) {}

  std::string name() const override { return allow_stop_ ? "random" : "sensor_only"; }
  bool privileged() const override { return false; }
  void Reset(int, const BatchSimulator&) override {}

  void Act(const BatchSimulator& sim, Action* actions) override {
    const EpisodeBatch& b = sim.batch();
    for (int s = 0; s < b.num_slots; ++s) {
      if (!sim.Running(s)) continue;
      CounterRng rng(seed_, b.episode[s]->key, static_cast<uint64_t>(b.steps[s]));
      actions[s] = allow_stop_ ? static_cast<Action>(rng.UniformInt(kNumActions))
                               : static_cast<Action>(1 + rng.UniformInt(kNumActions - 1));
    }
  }

  PolicyEpisodeStats Stats(int) const override { return {}; }

 private:
  uint64_t seed_;
  bool allow_stop_;
};

}  // namespace

std::unique_ptr<Policy> MakeOraclePolicy(int num_slots) { return std::make_unique<OraclePolicy>(num_slots); }
std::unique_ptr<Policy> MakeRandomPolicy(int num_slots, uint64_t seed) {
  return std::make_unique<RandomPolicy>(num_slots, seed, /*allow_stop=*/true);
}
std::unique_ptr<Policy> MakeSensorOnlyPolicy(int num_slots, uint64_t seed) {
  return std::make_unique<RandomPolicy>(num_slots, seed, /*allow_stop=*/false);
}

}  // namespace bn
