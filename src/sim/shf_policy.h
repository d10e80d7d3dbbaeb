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
#include "src/sim/map_policy.h"

namespace bn {

enum class ShfRescale {
  kCodeMinMax,  // s = (H - min H) / (max H - min H + 1e-6) over clusters, H = (n+ - n-) / k (the code)
  kPaperAlpha,  // alpha = (H + k) / 2k with H = n+ - n-, A = min(1, sum of alphas within r_SHF) (paper)
};

struct ShfConfig {
  FpeConfig fpe;             // map, plan (trajectory map, obstacle mask, A*), state machine, controller
  bool action_only = false;  // LFG: V = the action map alone (no clip, mask or trajectory map)
  int k = 5;                 // samples per polarity
  double temperature = 1.0;
  float r_shf_m = 0.1f;        // the 'LLM' action map radius
  double cluster_eps_m = 1.0;  // DBSCAN eps of the frontier clustering (min_samples 1)
  ShfRescale rescale = ShfRescale::kCodeMinMax;
  bool tolerant_parse = false;  // false: the code's strict parser (prompts.h ParseShfAnswer)
  uint64_t sample_seed = 0;     // request seeds = CounterRng(sample_seed, episode, plan) (the run's sim.seed)
  llm::LlmClientConfig llm;
};

// The FPE config, the SHF keys' ranges (ShfConfigKeys().Check) and the LLM client; errors name the key.
Status ValidateShfConfig(const ShfConfig& config);

template <class S>
class KeyTable;
// SHF's own policy.* keys (FPE's are FpeConfigKeys(), the client's llm::LlmClientConfigKeys()) and sim.seed.
const KeyTable<ShfConfig>& ShfConfigKeys();

struct ShfSlot;
struct ShfScratch;

class ShfPolicy final : public MapPolicy<ShfSlot, ShfScratch> {
 public:
  // Checks the config and creates the LLM client (loads the price table); errors name the key or file.
  static Result<std::unique_ptr<ShfPolicy>> Create(int num_slots, const ShfConfig& config) {
    return MakeLlmMapPolicy<ShfPolicy>(num_slots, config, ValidateShfConfig(config));
  }
  ShfPolicy(int num_slots, const ShfConfig& config, std::unique_ptr<llm::LlmClient> client);  // (use Create)
  ~ShfPolicy() override;

  std::string name() const override { return config_.action_only ? "lfg" : "shf"; }

 private:
  void ResetSlot(int s, const BatchSimulator& sim, ShfSlot& slot) override;
  // Approach, failure and no-navigable plans are FPE's; a normal plan clusters the frontiers, sorts the
  // entities into object sets and asks the LLM (or, without entities or clusters, finishes with 'Explore').
  void StartPlan(int s, const BatchSimulator& sim, ShfSlot& slot, ShfScratch& scratch) override;
  // The positive and the negative prompt, k samples each, one seed for both.
  std::vector<llm::ChatRequest> Requests(int s, ShfSlot& slot) override;
  // Votes -> cluster scores (or the FPE map when a request failed).
  LlmWait OnReplies(int s, ShfSlot& slot, const std::vector<std::optional<llm::ChatResponse>>& replies) override;
  // The 'LLM' (or 'Explore') action map, the fusion, p*, A* (a max V == 0 plan asks once more).
  void FinishPlan(int s, ShfSlot& slot, ShfScratch& scratch) override;

  ShfConfig config_;
};

}  // namespace bn
