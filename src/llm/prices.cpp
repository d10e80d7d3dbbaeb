#include "src/llm/prices.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

namespace bn::llm {

bool GlobMatch(const std::string& pattern, const std::string& text) {
  // Iterative matcher: remember the last '*' and retry from one character later on mismatch.
  size_t p = 0, t = 0, star = std::string::npos, mark = 0;
  while (t < text.size()) {
    if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = t;
    } else if (p < pattern.size() && pattern[p] == text[t]) {
      ++p;
      ++t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

Result<PriceTable> PriceTable::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound(path + ": cannot open the price table");
  std::stringstream ss;
  ss << in.rdbuf();
  return Parse(ss.str(), path);
}

Result<PriceTable> PriceTable::Parse(const std::string& yaml_text, const std::string& source_name) {
  PriceTable table;
  table.source_ = source_name;
  try {
    YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) return ParseError(source_name + ": expected a mapping with key 'models'");
    for (const auto& kv : root) {
      std::string key = kv.first.as<std::string>();
      if (key != "models") return ParseError(source_name + ": unknown key '" + key + "'");
    }
    YAML::Node models = root["models"];
    if (!models || !models.IsMap()) return ParseError(source_name + ": 'models' must be a mapping");
    for (const auto& kv : models) {
      ModelPrice price;
      price.pattern = kv.first.as<std::string>();
      const std::string where =
          source_name + ": line " + std::to_string(kv.first.Mark().line + 1) + ": model '" + price.pattern + "'";
      if (!kv.second.IsMap()) return ParseError(where + ": expected {input, cached_input, output}");
      bool has_input = false, has_output = false, has_cached = false;
      for (const auto& field : kv.second) {
        std::string name = field.first.as<std::string>();
        double value = 0;
        try {
          value = field.second.as<double>();
        } catch (const YAML::Exception&) {
          return ParseError(where + ": '" + name + "' is not a number");
        }
        if (value < 0) return ParseError(where + ": '" + name + "' is negative");
        if (name == "input") {
          price.input_per_mtok = value;
          has_input = true;
        } else if (name == "cached_input") {
          price.cached_input_per_mtok = value;
          has_cached = true;
        } else if (name == "output") {
          price.output_per_mtok = value;
          has_output = true;
        } else {
          return ParseError(where + ": unknown field '" + name + "'");
        }
      }
      if (!has_input || !has_output) return ParseError(where + ": needs both 'input' and 'output'");
      // Providers without a cache discount bill cached tokens as ordinary input.
      if (!has_cached) price.cached_input_per_mtok = price.input_per_mtok;
      table.entries_.push_back(price);
    }
  } catch (const YAML::Exception& e) {
    return ParseError(source_name + ": " + e.what());
  }
  return table;
}

Result<ModelPrice> PriceTable::Find(const std::string& model) const {
  const ModelPrice* best = nullptr;
  for (const ModelPrice& p : entries_) {
    if (p.pattern == model) return p;
    if (p.pattern.find('*') != std::string::npos && GlobMatch(p.pattern, model) &&
        (!best || p.pattern.size() > best->pattern.size())) {
      best = &p;
    }
  }
  if (best) return *best;
  return NotFound(source_ + ": no price for model '" + model +
                  "' (add it under 'models:'; local models can be listed with zero prices)");
}

double CostUsd(const ModelPrice& price, const Usage& usage) {
  const double cached = static_cast<double>(std::min(usage.cached_prompt_tokens, usage.prompt_tokens));
  const double uncached = static_cast<double>(usage.prompt_tokens) - cached;
  return (uncached * price.input_per_mtok + cached * price.cached_input_per_mtok +
          static_cast<double>(usage.completion_tokens) * price.output_per_mtok) *
         1e-6;
}

}  // namespace bn::llm
