#pragma once
// SHF (the paper's Semantic-Heuristic Frontier, §4.2, Algorithm 2) and its LFG variant as the code runs them
// (SCR objnav_agent --agent llm / lfg --gt_semantics; seed-code-facts §5.2, §5.3): FPE's map, scan/replan
// state machine and controller, with the 'Explore' action map replaced by the 'LLM' map of frontier-cluster
// scores voted by an LLM.
//
// A normal plan: frontiers -> DBSCAN clusters -> every seen entity's class goes to the set of the nearest
// cluster centre -> one positive and one negative prompt over the unique non-empty sets (k samples each) ->
// per-cluster scores -> the scores painted within r_SHF of each cluster's frontier points -> fusion, p*, A*.
// The prompts go out through the LlmClient; the slot is frozen (takes no step) until both replies are in,
// then the plan finishes in the next Act. Results therefore never depend on latency or batching.
// Approach (goal seen) and failure plans are FPE's (MakeFpePlan): the seed makes them without the LLM.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/llm/client.h"
#include "src/sim/fpe_policy.h"
#include "src/sim/llm_policy_support.h"

namespace bn {

enum class ShfRescale {
  kCodeMinMax,  // s = (H - min H) / (max H - min H + 1e-6) over clusters, H = (n+ - n-) / k (the code)
  kPaperAlpha,  // alpha = (H + k) / 2k with H = n+ - n-, A = min(1, sum of alphas within r_SHF) (paper)
};

struct ShfConfig {
  FpeConfig fpe;                    // map, plan (trajectory map, obstacle mask, A*), state machine, controller
  bool action_only = false;         // LFG: V = the action map alone (no clip, mask or trajectory map)
  int k = 5;                        // samples per polarity
  double temperature = 1.0;
  float r_shf_m = 0.1f;             // the 'LLM' action map radius
  double cluster_eps_m = 1.0;       // DBSCAN eps of the frontier clustering (min_samples 1)
  ShfRescale rescale = ShfRescale::kCodeMinMax;
  bool tolerant_parse = false;      // false: the code's strict parser (prompts.h ParseShfAnswer)
  uint64_t sample_seed = 0;         // request seeds = CounterRng(sample_seed, episode, plan) (the run's sim.seed)
  llm::LlmClientConfig llm;
};

Status ValidateShfConfig(const ShfConfig& config);

class ShfPolicy final : public LlmClientPolicy {
 public:
  // Creates the LLM client (loads the price table); errors name the llm.* key or file.
  static Result<std::unique_ptr<ShfPolicy>> Create(int num_slots, const ShfConfig& config);
  ~ShfPolicy() override;

  std::string name() const override { return config_.action_only ? "lfg" : "shf"; }
  bool privileged() const override { return config_.fpe.controller == FpeController::kGtFollower; }
  void Reset(int slot, const BatchSimulator& sim) override;
  void Pump() override;
  void Act(const BatchSimulator& sim, Action* actions) override;
  void Map(const BatchSimulator& sim, const std::vector<uint8_t>& frames) override;
  void Plan(const BatchSimulator& sim, const std::vector<uint8_t>& frames) override;
  bool Frozen(int slot) const override;
  PolicyEpisodeStats Stats(int slot) const override;
  std::string ProfileJson() const override;

  void SetPlanObserver(int slot, PlanObserver* observer) override;
  const FpeEpisodeMap* EpisodeMapOf(int slot) const override;

  struct Slot;
  struct ThreadScratch;

 private:
  ShfPolicy(int num_slots, const ShfConfig& config, std::unique_ptr<llm::LlmClient> client);
  void StartPlan(int slot, const BatchSimulator& sim, ThreadScratch& scratch);
  void FinishPlan(int slot, ThreadScratch& scratch);
  void SubmitPrompts(Slot& st);

  ShfConfig config_;
  std::vector<std::unique_ptr<Slot>> slots_;
  PerThread<ThreadScratch> scratch_;
};

}  // namespace bn
