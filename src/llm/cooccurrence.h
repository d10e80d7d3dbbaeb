#pragma once
// The `cooccurrence` backend of the local LLM server: answers the paper's prompts (SHF/LFG votes,
// DCoN, intuition) from the object–room table in configs/cooccurrence.yaml, in the formats the
// original code parses. Sampling is driven by a caller-provided CounterRng so every answer is a pure
// function of (server seed, request content, sample index).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "src/core/rng.h"
#include "src/core/status.h"
#include "src/llm/chat.h"

namespace bn::llm {

class CooccurrenceTable {
 public:
  static Result<CooccurrenceTable> Load(const std::string& path);
  static Result<CooccurrenceTable> Parse(const std::string& yaml_text, const std::string& source_name);

  const std::vector<std::string>& rooms() const { return rooms_; }
  // Lower-case, '_'/'-' to spaces, aliases, plural strip, last word: the table key, or "" if unknown.
  std::string Canonical(std::string_view name) const;
  // The object's room typicalities (one per room), with a room word in the name pulling it into
  // that room; nullopt when the name is unknown.
  std::optional<std::vector<double>> RoomWeights(std::string_view name) const;
  // Expected typicality of `goal` in the rooms where `object` is found: sum_r P(r|o) w_g(r); 1 when
  // both name the same thing; 0.25 when either is unknown.
  double Affinity(std::string_view object, std::string_view goal) const;

  struct ClusterScore {
    double score = 0;      // in [0, 1]
    int likely_room = -1;  // argmax_r P(r | cluster), -1 when no object is known
    bool contains_goal = false;
  };
  ClusterScore ScoreCluster(const std::vector<std::string>& objects, std::string_view goal) const;
  // "living room" for "living_room".
  std::string RoomDisplayName(int room) const;

 private:
  struct Object {
    std::string name;
    std::vector<double> weights;
  };
  const Object* Find(const std::string& key) const;
  std::vector<std::string> rooms_;
  std::vector<std::pair<std::string, int>> room_words_;  // longest first
  std::vector<std::pair<std::string, std::string>> aliases_;
  std::vector<Object> objects_;  // sorted by name
};

enum class PromptKind { kShfPositive, kShfNegative, kDcon, kIntuition, kUnknown };
PromptKind ClassifyPrompt(const std::vector<ChatMessage>& messages);

// What the backend understood of an SHF prompt (exposed for tests).
struct ShfPrompt {
  std::vector<std::vector<std::string>> clusters;  // in the prompt's order (cluster j = index j-1)
  std::string goal;
  bool negative = false;
};
// Reads "- Cluster j: a, b" or "j. a, b" lines and "... looking for <goal>?" from the last user message.
Result<ShfPrompt> ReadShfPrompt(const std::vector<ChatMessage>& messages);

class CooccurrenceBackend {
 public:
  struct Options {
    // Probability that a reply is wrapped in markdown (**Answer:** 3), which the strict parsers drop.
    double markdown_rate = 0;
  };
  CooccurrenceBackend(CooccurrenceTable table, Options options);

  // One completion. temperature <= 0 answers deterministically (the best choice); above 0 samples.
  std::string Complete(const std::vector<ChatMessage>& messages, double temperature, CounterRng& rng) const;

  const CooccurrenceTable& table() const { return table_; }

 private:
  std::string AnswerShf(const ShfPrompt& prompt, double temperature, CounterRng& rng, bool markdown) const;
  std::string AnswerDcon(const std::string& user_text, double temperature, CounterRng& rng, bool markdown) const;
  std::string AnswerIntuition(const std::string& user_text, double temperature, CounterRng& rng, bool markdown) const;
  CooccurrenceTable table_;
  Options options_;
};

}  // namespace bn::llm
