#pragma once
// USD prices per million tokens, loaded from configs/prices.yaml (never hard-coded).
#include <string>
#include <vector>

#include "src/core/status.h"
#include "src/llm/chat.h"

namespace bn::llm {

struct ModelPrice {
  std::string pattern;               // exact model name, or a glob with '*'
  double input_per_mtok = 0;         // uncached prompt tokens
  double cached_input_per_mtok = 0;  // prompt_tokens_details.cached_tokens
  double output_per_mtok = 0;        // completion tokens (all choices)
};

class PriceTable {
 public:
  // Parses a prices.yaml file; errors name the file and the model entry.
  static Result<PriceTable> Load(const std::string& path);
  static Result<PriceTable> Parse(const std::string& yaml_text, const std::string& source_name);

  // Exact name first, then the longest matching glob. NotFound names the model and the file.
  Result<ModelPrice> Find(const std::string& model) const;
  const std::vector<ModelPrice>& entries() const { return entries_; }

 private:
  std::vector<ModelPrice> entries_;
  std::string source_;
};

// cost = (prompt - cached)·input + cached·cached_input + completion·output, per million tokens.
double CostUsd(const ModelPrice& price, const Usage& usage);

// Shell-style glob with '*' only.
bool GlobMatch(const std::string& pattern, const std::string& text);

}  // namespace bn::llm
