#pragma once
// Shared pieces of the FPE tests: a small generated house dataset (made once per test binary), config
// loading, and a manual stepping harness that drives a BatchSimulator + FpePolicy through the evaluator's
// stages (ResetStage, StepBatch: act, move, sense, map, plan, score) so a test can look at the policy between
// steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "src/data/episode_io.h"
#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/evaluator.h"
#include "src/gen/house_dataset.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/episode_source.h"
#include "src/sim/fpe_policy.h"
#include "src/sim/step.h"
#include "tests/common/eval_run.h"
#include "tests/common/test_datasets.h"

namespace bn::fpe_testing {

inline std::string TmpDir(const std::string& name) { return bn::testing::ScratchDir("fpe", name); }

// 2 houses x 10 episodes.
inline const std::string& Dataset2x10() {
  static const std::string path = bn::testing::CachedHouseDataset(2, 10, 1);
  return path;
}

// configs/<name>.yaml on the small dataset, with extra overrides (the caller's win).
inline Result<ConfigTree> SmallConfig(const std::string& config_name, std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), "dataset.path=" + Dataset2x10());
  return LoadConfig(std::string(BN_SOURCE_DIR) + "/configs/" + config_name + ".yaml", overrides);
}

inline Result<EvalResult> RunSmall(const std::string& config_name, const std::string& out_dir, int threads, int batch,
                                   std::vector<std::string> overrides = {}, int64_t episodes = -1) {
  return bn::testing::RunEvalConfig(SmallConfig(config_name, std::move(overrides)), out_dir, threads, batch, episodes);
}

using bn::testing::ComparableLines;
using bn::testing::ReadLines;

// One simulator slot per episode index, stepped by hand.
class Harness {
 public:
  // The policy comes from the config (policy.name must be fpe).
  static Result<std::unique_ptr<Harness>> Create(const ConfigTree& config, int slots) {
    auto h = std::unique_ptr<Harness>(new Harness());
    BN_ASSIGN_OR_RETURN(EvalOptions options, EvalOptionsFromConfig(config));
    h->pool_ = std::make_unique<ScenePool>(options.navmesh);
    BN_ASSIGN_OR_RETURN(h->dataset_, LoadDataset(options.split_file));
    BN_ASSIGN_OR_RETURN(h->episodes_, BuildRunEpisodes(h->dataset_, options.scenes_dir, -1));
    BN_ASSIGN_OR_RETURN(h->sim_, BatchSimulator::Create(options.sim, slots));
    BN_ASSIGN_OR_RETURN(std::unique_ptr<Policy> policy, MakePolicyFromConfig(config, options.sim, slots));
    h->policy_.reset(dynamic_cast<FpePolicy*>(policy.release()));
    if (!h->policy_) return InvalidArgument("the config's policy is not fpe");
    h->actions_.assign(static_cast<size_t>(slots), Action::kStop);
    return h;
  }

  size_t num_episodes() const { return episodes_.size(); }
  const RunEpisode& episode(size_t i) const { return episodes_[i]; }

  // Starts episode `index` in `slot`.
  Status Start(int slot, size_t index) {
    const RunEpisode& e = episodes_[index];
    BN_ASSIGN_OR_RETURN(const SceneResources* scene, pool_->Acquire(e.spec.scene_id, e.scene_path));
    const std::vector<Status> status = sim_->Reset({slot}, {&e.spec}, {scene});
    BN_RETURN_IF_ERROR(status[0]);
    ResetStage(*sim_, policy_.get(), {slot}, {index}, nullptr, nullptr);
    return Status::Ok();
  }

  // One lockstep step in the evaluator's order; returns the actions taken.
  const std::vector<Action>& Step() {
    std::vector<uint8_t> running(static_cast<size_t>(sim_->num_slots()));
    for (int s = 0; s < sim_->num_slots(); ++s) running[static_cast<size_t>(s)] = sim_->Running(s) ? 1 : 0;
    StepBatch(*sim_, policy_.get(), actions_.data(), ActionSource::kPolicy, nullptr);
    taken_ = actions_;
    for (int s = 0; s < sim_->num_slots(); ++s) {
      if (!running[static_cast<size_t>(s)]) taken_[static_cast<size_t>(s)] = Action::kStop;
    }
    return taken_;
  }

  BatchSimulator& sim() { return *sim_; }
  FpePolicy& policy() { return *policy_; }

 private:
  Harness() = default;
  Dataset dataset_;
  std::vector<RunEpisode> episodes_;
  std::unique_ptr<ScenePool> pool_;
  std::unique_ptr<BatchSimulator> sim_;
  std::unique_ptr<FpePolicy> policy_;
  std::vector<Action> actions_, taken_;
};

}  // namespace bn::fpe_testing
