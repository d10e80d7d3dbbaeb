#pragma once
// The paper's prompts (Appendix D, verbatim) and the reply parsers exactly as the original code
// parses them, each with a tolerant switch. Sources: SHF/LFG = instructnav-scrutinized llm_agent.py
// (generate_options, choose_clusters); DCoN / intuition = InstructNav objnav_agent.py
// (query_chainon, query_gpt4v). See ../shared/reference/seed-code-facts.md §5.2–§5.4.
#include <string>
#include <string_view>
#include <vector>

#include "src/core/status.h"
#include "src/llm/chat.h"

namespace bn::llm {

// ---------------------------------------------------------------- SHF / LFG cluster votes
enum class VotePolarity { kPositive, kNegative };

const std::string& ShfSystemPrompt(VotePolarity polarity);
// One line per cluster, "- Cluster j: a, b, c\n" (j from 1), as generate_options writes it.
std::string ShfClusterOptions(const std::vector<std::vector<std::string>>& clusters);
// "I observe the following clusters of objects while exploring a house:\n\n<options>\nWhere should I
// search next if I am looking for <goal>?" (negative: "Where should I avoid spending time searching ...").
std::string ShfUserPrompt(const std::vector<std::vector<std::string>>& clusters, std::string_view goal,
                          VotePolarity polarity, std::string_view environment = "a house");
// [system, user] with plain string contents.
std::vector<ChatMessage> ShfMessages(const std::vector<std::vector<std::string>>& clusters, std::string_view goal,
                                     VotePolarity polarity);

struct ShfParseOptions {
  // false (the code): lower-case; the completion is dropped unless it contains "reasoning: "; the
  // text after the first "answer:" up to the newline is split on ',' and every piece must be a
  // Python int, otherwise the completion gives no votes.
  // true: also accepts markdown (**Answer:** 3), a missing reasoning, "Answer:" followed by the
  // numbers on the next line, and stray words ("cluster 3.") — every integer on the answer line counts.
  bool tolerant = false;
};
// The cluster numbers as written (not range-checked; duplicates kept). Empty = no votes.
std::vector<int> ParseShfAnswer(std::string_view completion, const ShfParseOptions& options = {});
// votes[j] = how often cluster j+1 was named over all completions, numbers outside [1, M] dropped.
// The caller divides by completions.size() (the code's denominator: completions, not valid ones).
std::vector<int> CountShfVotes(const std::vector<std::string>& completions, int num_clusters,
                               const ShfParseOptions& options = {});

// ---------------------------------------------------------------- InstructNav DCoN
const std::string& DconSystemPrompt();
// "Find the <X>." with plant -> potted_plant and tv_monitor -> television_set (translate_objnav).
std::string InstructNavGoal(std::string_view object_category);
// Python repr of a list of strings: ['chair', 'bed'] (what str() of the semantic clue dict prints).
std::string PythonStringListRepr(const std::vector<std::string>& items);
// "<Navigation Instruction>:<goal>, <Previous Plan>:{<summary>}, <Semantic Clue>:{'observed object': [...]}"
std::string DconUserPrompt(std::string_view instruct_goal, std::string_view trajectory_summary,
                           const std::vector<std::string>& observed_objects);
// [system (string), user (one text part)], as gpt_response sends them.
std::vector<ChatMessage> DconMessages(std::string_view instruct_goal, std::string_view trajectory_summary,
                                      const std::vector<std::string>& observed_objects);

struct DconAnswer {
  std::string reason;    // str() of the value ("" when absent)
  std::string action;    // str() of the value: 'Explore' -> Explore, None -> None
  std::string landmark;  // str() of the value
  bool flag = false;     // Python truthiness of the value (so the string 'False' is true, as in the code)
};
struct DconParseOptions {
  // true (the code): every space is removed before parsing, so 'Move Forward' -> 'MoveForward'.
  bool strip_spaces = true;
  // false (the code): the text from the first '{' to the first '}' must be a Python dict literal
  // holding the keys Action, Landmark and Flag.
  // true: also removes markdown fences/bold, matches braces with quotes respected, accepts JSON
  // true/false/null and keys in any case.
  bool tolerant = false;
};
Result<DconAnswer> ParseDconAnswer(std::string_view reply, const DconParseOptions& options = {});
// The code's trajectory_summary update: "A-L" when empty, else summary + "-A-L".
std::string AppendTrajectorySummary(const std::string& summary, const DconAnswer& answer);

// ---------------------------------------------------------------- InstructNav intuition (VLM)
const std::string& IntuitionSystemPrompt();
// "<Navigation Instruction>:<goal>\n <Sub Instruction>:<second-last '-' piece>-<last piece>"
std::string IntuitionUserPrompt(std::string_view instruct_goal, std::string_view trajectory_summary);
// [system (string), user (text part + image_url part)], as gptv_response sends them.
std::vector<ChatMessage> IntuitionMessages(std::string_view instruct_goal, std::string_view trajectory_summary,
                                           std::string image_data_url);
struct IntuitionParseOptions {
  // false (the code): the text from "Judgement: Direction", spaces removed, must be a Python int
  // after the last "Direction" (so trailing prose after the number makes it fail).
  // true: markdown removed, "Judgment" accepted, any case, the first integer after "direction".
  bool tolerant = false;
};
// The direction id as written (the caller range-checks; the code indexes a 12-view list with it).
Result<int> ParseIntuitionAnswer(std::string_view reply, const IntuitionParseOptions& options = {});

// ast.literal_eval of a list (or tuple) of strings, e.g. "['chair', 'bed']".
Result<std::vector<std::string>> ParsePythonStringList(std::string_view text);

// Python int(): surrounding whitespace, optional sign, digits with single '_' separators.
bool ParsePythonInt(std::string_view text, long long* value);

}  // namespace bn::llm
