#include "src/llm/cooccurrence.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>

#include "src/llm/prompts.h"

namespace bn::llm {

namespace {

std::string Normalize(std::string_view name) {
  std::string out;
  bool space = false;
  for (char c : name) {
    char l = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (l == '_' || l == '-' || std::isspace(static_cast<unsigned char>(l))) {
      space = !out.empty();
      continue;
    }
    if (space) out.push_back(' ');
    space = false;
    out.push_back(l);
  }
  return out;
}

bool HasWord(const std::string& text, const std::string& word) {
  size_t pos = 0;
  while ((pos = text.find(word, pos)) != std::string::npos) {
    const bool left = pos == 0 || text[pos - 1] == ' ';
    const size_t end = pos + word.size();
    const bool right = end == text.size() || text[end] == ' ';
    if (left && right) return true;
    pos = end;
  }
  return false;
}

std::string Sanitize(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '\'' || c == '"' || c == '{' || c == '}' || c == '\n' || c == '\\') continue;
    out.push_back(c);
  }
  return out;
}

std::string Article(const std::string& noun) {
  if (noun.empty()) return "a";
  return std::string("aeiou").find(noun[0]) != std::string::npos ? "an" : "a";
}

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

// Index drawn with probability proportional to exp((score - max) / tau).
size_t SoftmaxDraw(const std::vector<double>& scores, double tau, CounterRng& rng) {
  const double mx = *std::max_element(scores.begin(), scores.end());
  std::vector<double> w(scores.size());
  double total = 0;
  for (size_t i = 0; i < scores.size(); ++i) total += (w[i] = std::exp((scores[i] - mx) / tau));
  double u = rng.Uniform() * total;
  for (size_t i = 0; i < w.size(); ++i) {
    if ((u -= w[i]) < 0) return i;
  }
  return w.size() - 1;
}

size_t ArgMax(const std::vector<double>& v) {
  return static_cast<size_t>(std::max_element(v.begin(), v.end()) - v.begin());
}

std::string JoinInts(const std::vector<int>& ids) {
  std::string out;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (i) out += ", ";
    out += std::to_string(ids[i]);
  }
  return out;
}

std::string LastUserText(const std::vector<ChatMessage>& messages) {
  for (auto it = messages.rbegin(); it != messages.rend(); ++it) {
    if (it->role == "user") return it->JoinedText();
  }
  return {};
}

std::string SystemText(const std::vector<ChatMessage>& messages) {
  std::string out;
  for (const ChatMessage& m : messages) {
    if (m.role == "system" || m.role == "developer") out += m.JoinedText() + "\n";
  }
  return out;
}

}  // namespace

// ------------------------------------------------------------------ table
Result<CooccurrenceTable> CooccurrenceTable::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound(path + ": cannot open the co-occurrence table");
  std::stringstream ss;
  ss << in.rdbuf();
  return Parse(ss.str(), path);
}

Result<CooccurrenceTable> CooccurrenceTable::Parse(const std::string& yaml_text, const std::string& source) {
  CooccurrenceTable t;
  try {
    YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) return ParseError(source + ": expected a mapping");
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (key != "rooms" && key != "objects" && key != "aliases" && key != "room_words") {
        return ParseError(source + ": line " + std::to_string(kv.first.Mark().line + 1) + ": unknown key '" + key +
                          "'");
      }
    }
    if (!root["rooms"] || !root["rooms"].IsSequence() || root["rooms"].size() == 0) {
      return ParseError(source + ": 'rooms' must be a non-empty list");
    }
    for (const auto& r : root["rooms"]) t.rooms_.push_back(r.as<std::string>());
    auto room_index = [&](const std::string& name) -> int {
      auto it = std::find(t.rooms_.begin(), t.rooms_.end(), name);
      return it == t.rooms_.end() ? -1 : static_cast<int>(it - t.rooms_.begin());
    };
    if (!root["objects"] || !root["objects"].IsMap()) return ParseError(source + ": 'objects' must be a mapping");
    for (const auto& kv : root["objects"]) {
      Object o;
      o.name = Normalize(kv.first.as<std::string>());
      const std::string where =
          source + ": line " + std::to_string(kv.first.Mark().line + 1) + ": object '" + o.name + "'";
      if (!kv.second.IsMap()) return ParseError(where + ": expected {room: weight, ...}");
      o.weights.assign(t.rooms_.size(), 0.0);
      for (const auto& rw : kv.second) {
        const std::string room = rw.first.as<std::string>();
        const int r = room_index(room);
        if (r < 0) return ParseError(where + ": unknown room '" + room + "'");
        double w = 0;
        try {
          w = rw.second.as<double>();
        } catch (const YAML::Exception&) {
          return ParseError(where + ": weight of '" + room + "' is not a number");
        }
        if (!(w >= 0 && w <= 1)) return ParseError(where + ": weight of '" + room + "' is outside [0, 1]");
        o.weights[static_cast<size_t>(r)] = w;
      }
      if (std::accumulate(o.weights.begin(), o.weights.end(), 0.0) <= 0) {
        return ParseError(where + ": needs at least one room with a positive weight");
      }
      if (std::any_of(t.objects_.begin(), t.objects_.end(), [&](const Object& x) { return x.name == o.name; })) {
        return ParseError(where + ": listed twice");
      }
      t.objects_.push_back(std::move(o));
    }
    std::sort(t.objects_.begin(), t.objects_.end(), [](const Object& a, const Object& b) { return a.name < b.name; });
    if (root["aliases"]) {
      if (!root["aliases"].IsMap()) return ParseError(source + ": 'aliases' must be a mapping");
      for (const auto& kv : root["aliases"]) {
        const std::string from = Normalize(kv.first.as<std::string>());
        const std::string to = Normalize(kv.second.as<std::string>());
        if (!t.Find(to)) {
          return ParseError(source + ": line " + std::to_string(kv.first.Mark().line + 1) + ": alias '" + from +
                            "' points to unknown object '" + to + "'");
        }
        t.aliases_.emplace_back(from, to);
      }
    }
    if (root["room_words"]) {
      if (!root["room_words"].IsMap()) return ParseError(source + ": 'room_words' must be a mapping");
      for (const auto& kv : root["room_words"]) {
        const std::string word = Normalize(kv.first.as<std::string>());
        const std::string room = kv.second.as<std::string>();
        const int r = room_index(room);
        if (r < 0) {
          return ParseError(source + ": line " + std::to_string(kv.first.Mark().line + 1) + ": room word '" + word +
                            "' names unknown room '" + room + "'");
        }
        t.room_words_.emplace_back(word, r);
      }
      std::sort(t.room_words_.begin(), t.room_words_.end(),
                [](auto& a, auto& b) { return a.first.size() > b.first.size(); });
    }
  } catch (const YAML::Exception& e) {
    return ParseError(source + ": " + e.what());
  }
  return t;
}

const CooccurrenceTable::Object* CooccurrenceTable::Find(const std::string& key) const {
  auto it = std::lower_bound(objects_.begin(), objects_.end(), key,
                             [](const Object& o, const std::string& k) { return o.name < k; });
  return (it != objects_.end() && it->name == key) ? &*it : nullptr;
}

std::string CooccurrenceTable::Canonical(std::string_view raw) const {
  const std::string name = Normalize(raw);
  auto resolve = [&](const std::string& n) -> std::string {
    for (const auto& [from, to] : aliases_) {
      if (from == n) return to;
    }
    return Find(n) ? n : std::string();
  };
  auto with_plural = [&](const std::string& n) -> std::string {
    std::string r = resolve(n);
    if (!r.empty()) return r;
    if (n.size() > 3 && n.compare(n.size() - 2, 2, "es") == 0 && !(r = resolve(n.substr(0, n.size() - 2))).empty())
      return r;
    if (n.size() > 2 && n.back() == 's' && !(r = resolve(n.substr(0, n.size() - 1))).empty()) return r;
    return {};
  };
  std::string r = with_plural(name);
  if (!r.empty()) return r;
  const size_t space = name.rfind(' ');
  if (space != std::string::npos) return with_plural(name.substr(space + 1));
  return {};
}

std::optional<std::vector<double>> CooccurrenceTable::RoomWeights(std::string_view raw) const {
  const std::string name = Normalize(raw);
  int room = -1;
  for (const auto& [word, r] : room_words_) {
    if (HasWord(name, word)) {
      room = r;
      break;
    }
  }
  const Object* o = Find(Canonical(raw));
  if (!o && room < 0) return std::nullopt;
  std::vector<double> w = o ? o->weights : std::vector<double>(rooms_.size(), 0.0);
  if (room >= 0) {
    // "bathroom cabinet": the room word is stronger evidence than the object's usual rooms.
    for (double& x : w) x *= 0.3;
    w[static_cast<size_t>(room)] = std::max(o ? o->weights[static_cast<size_t>(room)] : 0.0, 0.9);
  }
  return w;
}

double CooccurrenceTable::Affinity(std::string_view object, std::string_view goal) const {
  const std::string co = Canonical(object), cg = Canonical(goal);
  if ((!co.empty() && co == cg) || Normalize(object) == Normalize(goal)) return 1.0;
  auto wo = RoomWeights(object);
  auto wg = RoomWeights(goal);
  if (!wo || !wg) return 0.25;
  const double total = std::accumulate(wo->begin(), wo->end(), 0.0);
  double a = 0;
  for (size_t r = 0; r < wo->size(); ++r) a += (*wo)[r] / total * (*wg)[r];
  return a;
}

CooccurrenceTable::ClusterScore CooccurrenceTable::ScoreCluster(const std::vector<std::string>& objects,
                                                                std::string_view goal) const {
  ClusterScore out;
  const std::string cg = Canonical(goal);
  std::vector<double> mix(rooms_.size(), 0.0);
  int known = 0;
  for (const std::string& o : objects) {
    if ((!cg.empty() && Canonical(o) == cg) || Normalize(o) == Normalize(goal)) out.contains_goal = true;
    auto w = RoomWeights(o);
    if (!w) continue;
    const double total = std::accumulate(w->begin(), w->end(), 0.0);
    for (size_t r = 0; r < mix.size(); ++r) mix[r] += (*w)[r] / total;
    ++known;
  }
  auto wg = RoomWeights(goal);
  if (known > 0) {
    for (double& m : mix) m /= known;
    out.likely_room = static_cast<int>(ArgMax(mix));
    if (wg) {
      for (size_t r = 0; r < mix.size(); ++r) out.score += mix[r] * (*wg)[r];
    } else {
      out.score = 0.25;
    }
  } else {
    // Nothing recognisable: mildly unpromising, below any cluster with a plausible room.
    out.score = wg ? 0.5 * std::accumulate(wg->begin(), wg->end(), 0.0) / static_cast<double>(wg->size()) : 0.15;
  }
  if (out.contains_goal) out.score = 1.0;
  return out;
}

std::string CooccurrenceTable::RoomDisplayName(int room) const {
  if (room < 0 || room >= static_cast<int>(rooms_.size())) return "unknown room";
  std::string name = rooms_[static_cast<size_t>(room)];
  std::replace(name.begin(), name.end(), '_', ' ');
  if (name == "outdoor") name = "outdoor area";
  return name;
}

// ------------------------------------------------------------------ prompt understanding
PromptKind ClassifyPrompt(const std::vector<ChatMessage>& messages) {
  const std::string user = LastUserText(messages);
  const std::string system = SystemText(messages);
  if (user.find("clusters of objects") != std::string::npos) {
    if (user.find("avoid spending time") != std::string::npos) return PromptKind::kShfNegative;
    if (user.find("search next") != std::string::npos) return PromptKind::kShfPositive;
    return system.find("not waste time") != std::string::npos ? PromptKind::kShfNegative : PromptKind::kShfPositive;
  }
  if (user.find("<Semantic Clue>") != std::string::npos || system.find("wheeled mobile robot") != std::string::npos) {
    return PromptKind::kDcon;
  }
  if (user.find("<Sub Instruction>") != std::string::npos || system.find("Judgement") != std::string::npos) {
    return PromptKind::kIntuition;
  }
  return PromptKind::kUnknown;
}

Result<ShfPrompt> ReadShfPrompt(const std::vector<ChatMessage>& messages) {
  ShfPrompt out;
  const std::string user = LastUserText(messages);
  out.negative = ClassifyPrompt(messages) == PromptKind::kShfNegative;
  std::istringstream lines(user);
  std::string line;
  while (std::getline(lines, line)) {
    std::string t = Trim(line);
    if (!t.empty() && t[0] == '-') t = Trim(t.substr(1));
    const std::string lower = Normalize(t.substr(0, 8));
    if (lower.rfind("cluster", 0) == 0) t = Trim(t.substr(7));
    size_t k = 0;
    while (k < t.size() && std::isdigit(static_cast<unsigned char>(t[k]))) ++k;
    if (k == 0 || k > 4) continue;
    const int id = std::stoi(t.substr(0, k));
    size_t sep = t.find_first_of(":.", k);
    if (sep == std::string::npos) continue;
    // "- Cluster 2 (explored): ..." carries an annotation before the colon.
    if (Trim(t.substr(k, sep - k)).find_first_not_of("()abcdefghijklmnopqrstuvwxyz ") != std::string::npos) continue;
    std::vector<std::string> objects;
    std::stringstream items(t.substr(sep + 1));
    std::string item;
    while (std::getline(items, item, ',')) {
      item = Trim(item);
      if (!item.empty()) objects.push_back(item);
    }
    if (id < 1) continue;
    if (out.clusters.size() < static_cast<size_t>(id)) out.clusters.resize(static_cast<size_t>(id));
    out.clusters[static_cast<size_t>(id - 1)] = std::move(objects);
  }
  const size_t at = user.rfind("looking for ");
  if (at != std::string::npos) {
    std::string goal = user.substr(at + 12);
    goal = goal.substr(0, goal.find_first_of("?\n"));
    goal = Trim(goal);
    while (!goal.empty() && (goal.back() == '.' || goal.back() == '!')) goal.pop_back();
    for (const char* article : {"a ", "an ", "the "}) {
      if (goal.rfind(article, 0) == 0) goal = goal.substr(std::strlen(article));
    }
    out.goal = goal;
  }
  if (out.clusters.empty()) return ParseError("SHF prompt lists no clusters");
  if (out.goal.empty()) return ParseError("SHF prompt names no goal ('... looking for <goal>?')");
  return out;
}

// ------------------------------------------------------------------ answers
CooccurrenceBackend::CooccurrenceBackend(CooccurrenceTable table, Options options)
    : table_(std::move(table)), options_(options) {}

std::string CooccurrenceBackend::Complete(const std::vector<ChatMessage>& messages, double temperature,
                                          CounterRng& rng) const {
  const bool markdown = options_.markdown_rate > 0 && rng.Uniform() < options_.markdown_rate;
  switch (ClassifyPrompt(messages)) {
    case PromptKind::kShfPositive:
    case PromptKind::kShfNegative: {
      Result<ShfPrompt> prompt = ReadShfPrompt(messages);
      if (!prompt.ok()) return "Reasoning: I could not read the clusters in the question.\nAnswer: ";
      return AnswerShf(*prompt, temperature, rng, markdown);
    }
    case PromptKind::kDcon: return AnswerDcon(LastUserText(messages), temperature, rng, markdown);
    case PromptKind::kIntuition: return AnswerIntuition(LastUserText(messages), temperature, rng, markdown);
    case PromptKind::kUnknown: break;
  }
  return "I am the batchnav co-occurrence backend. I answer the SHF/LFG cluster-vote prompts and InstructNav's "
         "DCoN and intuition prompts only.";
}

std::string CooccurrenceBackend::AnswerShf(const ShfPrompt& prompt, double temperature, CounterRng& rng,
                                           bool markdown) const {
  const size_t m = prompt.clusters.size();
  std::vector<double> scores(m);
  std::string reasoning;
  for (size_t j = 0; j < m; ++j) {
    auto s = table_.ScoreCluster(prompt.clusters[j], prompt.goal);
    scores[j] = prompt.clusters[j].empty() ? 0.0 : s.score;
    reasoning += "Cluster " + std::to_string(j + 1);
    if (s.contains_goal) {
      reasoning += " contains " + Article(prompt.goal) + " " + prompt.goal + " itself. ";
    } else if (s.likely_room >= 0) {
      const std::string room = table_.RoomDisplayName(s.likely_room);
      reasoning += " contains items that are likely part of " + Article(room) + " " + room + ". ";
    } else {
      reasoning += " contains items I cannot place in a particular room. ";
    }
  }
  // Where the goal usually is, for the explanation.
  if (auto wg = table_.RoomWeights(prompt.goal)) {
    std::vector<size_t> order(wg->size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return (*wg)[a] > (*wg)[b]; });
    const std::string r1 = table_.RoomDisplayName(static_cast<int>(order[0]));
    std::string sentence = Article(prompt.goal);
    sentence[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(sentence[0])));
    reasoning += sentence + " " + prompt.goal + " is typically located in " + Article(r1) + " " + r1;
    if (order.size() > 1 && (*wg)[order[1]] > 0.3) {
      const std::string r2 = table_.RoomDisplayName(static_cast<int>(order[1]));
      reasoning += " or " + Article(r2) + " " + r2;
    }
    reasoning += ", ";
  } else {
    reasoning += "I am not sure where " + Article(prompt.goal) + " " + prompt.goal + " is usually kept, ";
  }

  const double tau = 0.2 * temperature;
  const size_t best = ArgMax(scores);
  std::vector<int> answer;
  if (!prompt.negative) {
    if (temperature <= 1e-6) {
      for (size_t j = 0; j < m; ++j) {
        if (scores[j] >= scores[best] - 1e-9) answer.push_back(static_cast<int>(j + 1));
      }
    } else {
      const size_t first = SoftmaxDraw(scores, tau, rng);
      answer.push_back(static_cast<int>(first + 1));
      if (m > 1 && rng.Uniform() < 0.3) {
        std::vector<double> rest = scores;
        rest[first] = -1e9;
        const size_t second = SoftmaxDraw(rest, tau, rng);
        if (scores[second] >= 0.75 * scores[first]) answer.push_back(static_cast<int>(second + 1));
      }
    }
    std::sort(answer.begin(), answer.end());
    reasoning += "so we should check cluster" + std::string(answer.size() > 1 ? "s " : " ") + JoinInts(answer) + ".";
  } else {
    const double cut = 0.5 * scores[best];
    for (size_t j = 0; j < m; ++j) {
      if (j == best) continue;
      bool include;
      if (temperature <= 1e-6) {
        include = scores[j] < cut;
      } else {
        const double p = 1.0 / (1.0 + std::exp(-(cut - scores[j]) / tau));
        include = rng.Uniform() < p;
      }
      if (include) answer.push_back(static_cast<int>(j + 1));
    }
    if (answer.empty()) {
      reasoning += "and none of the clusters is clearly a waste of time.";
    } else {
      reasoning += "so it is not likely to be near cluster" + std::string(answer.size() > 1 ? "s " : " ") +
                   JoinInts(answer) + " and we should avoid searching those spaces.";
    }
  }
  if (markdown) return "**Reasoning:** " + reasoning + "\n\n**Answer:** " + JoinInts(answer);
  return "Reasoning: " + reasoning + "\nAnswer: " + JoinInts(answer);
}

std::string CooccurrenceBackend::AnswerDcon(const std::string& user, double temperature, CounterRng& rng,
                                            bool markdown) const {
  std::string goal;
  if (size_t a = user.find("Find the <"); a != std::string::npos) {
    goal = user.substr(a + 10, user.find('>', a + 10) - (a + 10));
  } else if (size_t b = user.find("Find the "); b != std::string::npos) {
    goal = user.substr(b + 9, user.find_first_of(".,", b + 9) - (b + 9));
  }
  goal = Trim(goal);
  std::vector<std::string> recent;  // landmarks of the last two plan steps
  if (size_t p = user.find("<Previous Plan>:{"); p != std::string::npos) {
    const std::string plan = user.substr(p + 17, user.find('}', p + 17) - (p + 17));
    std::vector<std::string> pieces;
    std::stringstream ss(plan);
    std::string piece;
    while (std::getline(ss, piece, '-')) pieces.push_back(piece);
    for (size_t i = 1; i < pieces.size(); i += 2) recent.push_back(pieces[i]);
    if (recent.size() > 2) recent.erase(recent.begin(), recent.end() - 2);
  }
  std::vector<std::string> observed;
  if (size_t c = user.find("'observed object':"); c != std::string::npos) {
    const size_t open = user.find('[', c);
    const size_t close = user.rfind(']');
    if (open != std::string::npos && close != std::string::npos && close > open) {
      auto list = ParsePythonStringList(std::string_view(user).substr(open, close - open + 1));
      if (list.ok()) observed = *list;
    }
  }
  std::string action = "Explore", landmark = goal, reason;
  bool flag = false;
  auto same = [&](const std::string& a, const std::string& b) {
    const std::string ca = table_.Canonical(a);
    return (!ca.empty() && ca == table_.Canonical(b)) || Normalize(a) == Normalize(b);
  };
  auto found = std::find_if(observed.begin(), observed.end(), [&](const std::string& o) { return same(o, goal); });
  if (!goal.empty() && found != observed.end()) {
    action = "Approach";
    landmark = *found;
    flag = true;
    reason = "I have observed " + Article(landmark) + " " + landmark + ", which is the " + goal + " I am looking for.";
  } else {
    std::vector<std::string> candidates;
    for (const std::string& o : observed) {
      if (std::any_of(candidates.begin(), candidates.end(),
                      [&](const std::string& c) { return Normalize(c) == Normalize(o); }))
        continue;
      if (std::any_of(recent.begin(), recent.end(), [&](const std::string& r) { return same(r, o); })) continue;
      candidates.push_back(o);
    }
    if (candidates.empty()) {
      reason = "Nothing observed so far is related to the " + goal + ", so I should explore new areas.";
    } else {
      std::vector<double> scores;
      for (const std::string& c : candidates) scores.push_back(table_.Affinity(c, goal));
      const size_t pick = temperature <= 1e-6 ? ArgMax(scores) : SoftmaxDraw(scores, 0.1 * temperature, rng);
      landmark = candidates[pick];
      action = scores[pick] >= 0.6 ? "Approach" : "Explore";
      auto w = table_.RoomWeights(goal);
      const std::string room = w ? table_.RoomDisplayName(static_cast<int>(ArgMax(*w))) : std::string("house");
      reason = "The " + goal + " is usually in the " + room + " and the " + landmark +
               (scores[pick] >= 0.3 ? " is often found near it" : " is the most related object observed") +
               ", so the " + landmark + " is a good landmark.";
    }
  }
  const std::string dict = "{'Reason':'" + Sanitize(reason) + "', 'Action':'" + action + "', 'Landmark':'" +
                           Sanitize(landmark) + "', 'Flag':" + (flag ? "True" : "False") + "}";
  if (markdown) return "```python\nAnswer=" + dict + "\n```";
  return "Answer=" + dict;
}

std::string CooccurrenceBackend::AnswerIntuition(const std::string& user, double temperature, CounterRng& rng,
                                                 bool markdown) const {
  std::string sub;
  if (size_t s = user.find("<Sub Instruction>:"); s != std::string::npos) sub = Trim(user.substr(s + 18));
  static const int kDirections[] = {1, 11, 3, 9, 5, 7};
  static const double kWeights[] = {3, 3, 2, 2, 1, 1};  // ahead first; 5 and 7 are where we came from
  int direction = 1;
  if (temperature > 1e-6) {
    double u = rng.Uniform() * 12.0;
    for (int i = 0; i < 6; ++i) {
      if ((u -= kWeights[i]) < 0) {
        direction = kDirections[i];
        break;
      }
    }
  }
  const std::string thinking = "The sub-instruction is " + Sanitize(sub.empty() ? std::string("to explore") : sub) +
                               ". Direction " + std::to_string(direction) +
                               " shows the most open space towards unexplored areas that fit it.";
  if (markdown)
    return "**Thinking Process:** " + thinking + "\n\n**Judgement:** Direction " + std::to_string(direction);
  return "Thinking Process: " + thinking + "\nJudgement: Direction " + std::to_string(direction);
}

}  // namespace bn::llm
