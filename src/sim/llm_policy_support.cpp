#include "src/sim/llm_policy_support.h"

#include <utility>

#include "src/core/rng.h"
#include "src/sim/episode_spec.h"

namespace bn {

std::string LlmClientProfileJson(const llm::LlmClient& client) {
  const llm::LlmClientStats c = client.Stats();
  return "\"llm\": {\"submitted\": " + std::to_string(c.submitted) +
         ", \"http_requests\": " + std::to_string(c.http_requests) + ", \"retries\": " + std::to_string(c.retries) +
         ", \"failed\": " + std::to_string(c.failed) + "}";
}

void LlmSeedStream::Reset(const EpisodeSpec& episode) {
  episode_key = HashString(episode.scene_id + "/" + episode.episode_id);
  submissions = 0;
}

uint64_t LlmSeedStream::Next(uint64_t sample_seed) {
  return CounterRng(sample_seed, episode_key, submissions++).NextU64() >> 11;
}

void CountLlmReply(const llm::ChatResponse& reply, PolicyEpisodeStats* stats) {
  stats->api_calls += 1;
  stats->prompt_tokens += reply.usage.prompt_tokens;
  stats->completion_tokens += reply.usage.completion_tokens;
  stats->cost_usd += reply.cost_usd;
  stats->llm_retries += reply.retries;
}

void AddLlmWait(std::chrono::steady_clock::time_point start, PolicyEpisodeStats* stats) {
  stats->llm_wait_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

const std::vector<std::pair<std::string, bool>>& LlmReplyParserNames() {
  static const std::vector<std::pair<std::string, bool>> names = {{"strict", false}, {"tolerant", true}};
  return names;
}

}  // namespace bn
