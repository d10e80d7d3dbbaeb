#pragma once
// What the LLM policies (SHF / LFG in shf_policy.h, InstructNav-GT in instructnav_policy.h) share around
// their FPE agents besides MapPolicy (which owns the client and the waiting): the per-episode request seeds,
// the per-reply accounting and the profile's "llm" object.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "src/llm/client.h"
#include "src/sim/policy.h"

namespace bn {

struct EpisodeSpec;

// The client's counters as the profile's member `"llm": {...}`.
std::string LlmClientProfileJson(const llm::LlmClient& client);

// The seeds of one episode's requests: the n-th submission of the episode gets
// CounterRng(sample_seed, HashString(scene_id/episode_id), n). A temperature-1 API samples afresh at every
// request; a seed per submission gives a seeded server the same behaviour (a repeated prompt gets new
// samples) while replies stay reproducible and cacheable.
struct LlmSeedStream {
  uint64_t episode_key = 0;  // HashString(scene_id/episode_id); also keys a policy's own fallback draws
  uint64_t submissions = 0;  // seeds handed out this episode

  void Reset(const EpisodeSpec& episode);
  // The next submission's seed, 53 bits so it (and a fan-out's seed + i) stays an exact JSON number.
  uint64_t Next(uint64_t sample_seed);
};

// One reply into the episode's counters: a paid call, its tokens, cost and client retries.
void CountLlmReply(const llm::ChatResponse& reply, PolicyEpisodeStats* stats);

// The time a slot was frozen waiting for replies, from `start` to now, into stats->llm_wait_s.
void AddLlmWait(std::chrono::steady_clock::time_point start, PolicyEpisodeStats* stats);

// policy.parse, the names of the reply parsers (a policy's tolerant_parse): "strict" (the code's), "tolerant".
const std::vector<std::pair<std::string, bool>>& LlmReplyParserNames();

}  // namespace bn
