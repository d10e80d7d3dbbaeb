#include "src/llm/prompts.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstring>
#include <map>
#include <memory>

namespace bn::llm {

namespace {

// Appendix D of the paper, evaluated as the Python literals they are (backslash-newline joins lines
// without a space, \" becomes ").
constexpr const char* kDconSystemPrompt =
    "You are a wheeled mobile robot working in an indoor environment.And you are required to finish a "
    "navigation task indicated by a human instruction in a new house.Your task is to make a navigation "
    "plan for finishing the task as soon as possible.The navigation plan should be formulated as a chain "
    "as {<Action_1> - <Landmark_1> - <Action_2> - <Landmark_2> ...}.To make the plan, I will provide you "
    "the following elements:(1) <Navigation Instruction>: The navigation instruction given by the "
    "human.(2) <Previous Plan>: The completed steps in the plan recording your history trajectory.(3) "
    "<Semantic Clue>: The list recording all the observed rooms and objects in this house from your "
    "perspective.The allowed <Action> in the plan contains ['Explore','Approach','Move Forward','Turn "
    "Left','Turn Right','Turn Around'].The action 'Explore' will lead you to the exploration frontiers "
    "to help unlock new areas.The action 'Approach' will lead you close to a specific object or room for "
    "more detailed observations.The allowed <Landmark> should be one appeared semantic instance in the "
    "<Navigation Instruction> or <Semantic Clue>.Do not output an imagined instance as <Landmark> which "
    "has not been observerd in <Semantic Clue> or mentioned in the <Navigation Instruction>.To select "
    "the landmark, you should consider the common house layout, human's habit of objects placement and "
    "the task navigation instruction.For example, the sofa is often close to a television, therefore, "
    "sofa is a good landmark for finding the television and to satisfy the human entertainment demand.If "
    "the action and landmark is clearly specified in the instruction like 'walk forward to the "
    "television', then you can directly decompose the instruction into 'Move_Forward' - 'Television' "
    "without 'Explore' action.You only need to plan one <Action> and one <Landmark> ahead, besides, you "
    "should output a flag to indicate whether you have finished the navigation task.Therefore, your "
    "output answer should be formatted as Answer={'Reason':<Your Reason>, 'Action':<Chosen Action>, "
    "'Landmark':<Chosen Instance>, 'Flag':<Task Finished Flag>}.If you find a specific instance of the "
    "target object or a synonyms object, the output 'Flag' should be True.Try to select the <Landmark> "
    "that is closely related to the <Navigation Instruction> according to the human habit.Try not "
    "repeatly select the same <Landmark> as the <Previous Plan>.";

constexpr const char* kIntuitionSystemPrompt =
    "You are an indoor navigation agent. I give you a panoramic observation image, complete navigation "
    "instruction and the sub-instruction you should execute now.  Direction 1 and 11 are ahead, "
    "Direction 5 and 7 are back, Direction 3 is to the right, and Direction 9 is to the left. Please "
    "carefully analyze visual information in each direction and judge which direction is most suitable "
    "for next movement according to the act and landmark mentioned in the sub-instruction. You answer "
    "should follow \"Thinking Process\" and \"Judgement\". In the \"Judgement: \" field, you should only "
    "write down direction ID you choose. If you think you have arrived the destination, you can answer "
    "\"Stop\" in the \"Judgement: \" field. Note that the \"Direction 5\" and \"Direction 7\" are the "
    "directions you just came from. Generally, the direction with more navigation landmarks in the "
    "complete navigation instruction is better.";

// The seed's two SHF system prompts (positive and negative) share their opening, the example's observation and
// reasoning opening and the first considerations word for word; they are kept as those pieces, and each prompt is
// the seed's text to the byte.
constexpr const char* kShfIntro =
    "You are a robot exploring an environment for the first time. You will be given an object to look "
    "for and should provide guidance of where to explore based on a series of observations. Observations "
    "will be given as a list of object clusters numbered 1 to N. \n"
    "\n";

constexpr const char* kShfExampleObservation =
    "Example\n"
    "\n"
    "User:\n"
    "I observe the following clusters of objects while exploring a house:\n"
    "\n"
    "1. sofa, tv, speaker\n"
    "2. desk, chair, computer\n"
    "3. sink, microwave, refrigerator\n"
    "\n";

constexpr const char* kShfExampleReasoning =
    "Assistant:\n"
    "Reasoning: Cluster 1 contains items that are likely part of an entertainment room. Cluster 2 "
    "contains objects that are likely part of an office room and cluster 3 contains items likely found "
    "in a kitchen. ";

constexpr const char* kShfConsiderations =
    "\n"
    "\n"
    "Other considerations \n"
    "\n"
    "1. You will only be given a list of common items found in the environment. You will not be given "
    "room labels. Use your best judgment when determining what room a cluster of objects is likely to be "
    "in.\n"
    "2. Provide reasoning for each cluster before giving the final answer";

std::string ShfPositiveSystemPrompt() {
  return std::string(kShfIntro) +
         "Your job is to provide guidance about where we should explore next. For example if we are in a "
         "house and looking for a tv we should explore areas that typically have tv's such as bedrooms and "
         "living rooms.\n"
         "\n"
         "You should always provide reasoning along with a number identifying where we should explore. If "
         "there are multiple right answers you should separate them with commas. Always include Reasoning: "
         "<your reasoning> and Answer: <your answer(s)>. If there are no suitable answers leave the space "
         "afters Answer: blank.\n"
         "\n" +
         kShfExampleObservation + "Where should I search next if I am looking for a knife?\n\n" + kShfExampleReasoning +
         "Because we are looking for a knife which is typically located in a kitchen, so we "
         "should check cluster 3.\n"
         "Answer: 3\n" +
         kShfConsiderations +
         ".\n"
         "3. Feel free to think multiple steps in advance; for example if one room is typically located near "
         "another then it is ok to use that information to provide higher scores in that direction.\n";
}

std::string ShfNegativeSystemPrompt() {
  return std::string(kShfIntro) +
         "Your job is to provide guidance about where we should not waste time exploring. For example if we "
         "are in a house and looking for a tv we should not waste time looking in the bathroom. It is your "
         "job to point this out. \n"
         "\n"
         "You should always provide reasoning along with a number identifying where we should not explore. If "
         "there are multiple right answers you should separate them with commas. Always include Reasoning: "
         "<your reasoning> and Answer: <your answer(s)>. If there are no suitable answers leave the space "
         "after Answer: blank.\n"
         "\n" +
         kShfExampleObservation + "Where should I avoid spending time searching if I am looking for a knife?\n\n" +
         kShfExampleReasoning +
         "A knife is not likely to be in an entertainment room or an office room so we should "
         "avoid searching those spaces.\n"
         "Answer: 1,2\n" +
         kShfConsiderations + "\n";
}

bool IsPySpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

std::string AsciiLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string RemoveChars(std::string_view s, std::string_view chars) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (chars.find(c) == std::string_view::npos) out.push_back(c);
  }
  return out;
}

std::string ReplaceAll(std::string s, std::string_view from, std::string_view to) {
  size_t pos = 0;
  while ((pos = s.find(from, pos)) != std::string::npos) {
    s.replace(pos, from.size(), to);
    pos += to.size();
  }
  return s;
}

// Every run of ASCII digits in `s`, in order.
std::vector<int> AllIntegers(std::string_view s) {
  std::vector<int> out;
  for (size_t i = 0; i < s.size();) {
    if (std::isdigit(static_cast<unsigned char>(s[i]))) {
      size_t j = i;
      long long v = 0;
      while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) {
        if (v < 1000000000) v = v * 10 + (s[j] - '0');
        ++j;
      }
      out.push_back(static_cast<int>(v));
      i = j;
    } else {
      ++i;
    }
  }
  return out;
}

// ------------------------------------------------------------------ a Python literal subset
// What ast.literal_eval accepts for the DCoN answers: str (with adjacent-literal concatenation), int,
// float, True/False/None, list, tuple, set and dict. `json_words` adds true/false/null.
struct PyValue {
  enum class Kind { kNone, kBool, kInt, kFloat, kStr, kList, kTuple, kSet, kDict };
  Kind kind = Kind::kNone;
  bool b = false;
  long long i = 0;
  double f = 0;
  std::string s;
  std::vector<PyValue> items;                        // list / tuple / set
  std::vector<std::pair<PyValue, PyValue>> entries;  // dict
};

std::string PyRepr(const PyValue& v);

std::string PyStrRepr(const std::string& s) {
  // Python picks single quotes unless the text holds ' and no ".
  const bool has_single = s.find('\'') != std::string::npos;
  const bool has_double = s.find('"') != std::string::npos;
  const char q = (has_single && !has_double) ? '"' : '\'';
  std::string out(1, q);
  for (char c : s) {
    if (c == '\\')
      out += "\\\\";
    else if (c == q) {
      out += '\\';
      out += c;
    } else if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else if (c == '\t')
      out += "\\t";
    else
      out += c;
  }
  out += q;
  return out;
}

std::string PyFloatRepr(double f) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), f);
  std::string s(buf, res.ptr);
  if (s == "inf") return "inf";
  if (s == "-inf") return "-inf";
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

// str(value): strings print raw, everything else as repr.
std::string PyStr(const PyValue& v) { return v.kind == PyValue::Kind::kStr ? v.s : PyRepr(v); }

std::string PyRepr(const PyValue& v) {
  switch (v.kind) {
    case PyValue::Kind::kNone: return "None";
    case PyValue::Kind::kBool: return v.b ? "True" : "False";
    case PyValue::Kind::kInt: return std::to_string(v.i);
    case PyValue::Kind::kFloat: return PyFloatRepr(v.f);
    case PyValue::Kind::kStr: return PyStrRepr(v.s);
    case PyValue::Kind::kList:
    case PyValue::Kind::kTuple:
    case PyValue::Kind::kSet: {
      const char* open = v.kind == PyValue::Kind::kList ? "[" : v.kind == PyValue::Kind::kTuple ? "(" : "{";
      const char* close = v.kind == PyValue::Kind::kList ? "]" : v.kind == PyValue::Kind::kTuple ? ")" : "}";
      std::string out = open;
      for (size_t k = 0; k < v.items.size(); ++k) {
        if (k) out += ", ";
        out += PyRepr(v.items[k]);
      }
      if (v.kind == PyValue::Kind::kTuple && v.items.size() == 1) out += ",";
      return out + close;
    }
    case PyValue::Kind::kDict: {
      std::string out = "{";
      for (size_t k = 0; k < v.entries.size(); ++k) {
        if (k) out += ", ";
        out += PyRepr(v.entries[k].first) + ": " + PyRepr(v.entries[k].second);
      }
      return out + "}";
    }
  }
  return "None";
}

bool PyTruthy(const PyValue& v) {
  switch (v.kind) {
    case PyValue::Kind::kNone: return false;
    case PyValue::Kind::kBool: return v.b;
    case PyValue::Kind::kInt: return v.i != 0;
    case PyValue::Kind::kFloat: return v.f != 0;
    case PyValue::Kind::kStr: return !v.s.empty();
    case PyValue::Kind::kList:
    case PyValue::Kind::kTuple:
    case PyValue::Kind::kSet: return !v.items.empty();
    case PyValue::Kind::kDict: return !v.entries.empty();
  }
  return false;
}

class PyLiteralParser {
 public:
  PyLiteralParser(std::string_view text, bool json_words) : t_(text), json_words_(json_words) {}

  Result<PyValue> ParseAll() {
    PyValue v;
    BN_RETURN_IF_ERROR(Value(&v, 0));
    SkipSpace();
    if (p_ != t_.size()) return Error("unexpected text after the literal");
    return v;
  }

 private:
  Status Error(const std::string& what) const {
    return ParseError("not a Python literal at offset " + std::to_string(p_) + ": " + what);
  }
  void SkipSpace() {
    while (p_ < t_.size() && IsPySpace(t_[p_])) ++p_;
  }
  bool Word(std::string_view w) {
    if (t_.substr(p_, w.size()) != w) return false;
    size_t end = p_ + w.size();
    if (end < t_.size() && (std::isalnum(static_cast<unsigned char>(t_[end])) || t_[end] == '_')) return false;
    p_ = end;
    return true;
  }

  Status Value(PyValue* out, int depth) {
    if (depth > 32) return Error("nesting too deep");
    SkipSpace();
    if (p_ >= t_.size()) return Error("unexpected end");
    const char c = t_[p_];
    if (c == '\'' || c == '"') {
      out->kind = PyValue::Kind::kStr;
      // Adjacent literals concatenate ('a' 'b' == 'ab'), which matters once spaces are stripped.
      do {
        std::string piece;
        BN_RETURN_IF_ERROR(String(&piece));
        out->s += piece;
        SkipSpace();
      } while (p_ < t_.size() && (t_[p_] == '\'' || t_[p_] == '"'));
      return Status::Ok();
    }
    if (c == '[') return Sequence(out, ']', PyValue::Kind::kList, depth);
    if (c == '(') return Sequence(out, ')', PyValue::Kind::kTuple, depth);
    if (c == '{') return Braces(out, depth);
    // Python's literals, and JSON's where the reader accepts them.
    struct Literal {
      const char* word;
      PyValue::Kind kind;
      bool value, json;
    };
    static constexpr Literal kLiterals[] = {
        {"True", PyValue::Kind::kBool, true, false},  {"False", PyValue::Kind::kBool, false, false},
        {"None", PyValue::Kind::kNone, false, false}, {"true", PyValue::Kind::kBool, true, true},
        {"false", PyValue::Kind::kBool, false, true}, {"null", PyValue::Kind::kNone, false, true}};
    for (const Literal& l : kLiterals) {
      if ((!l.json || json_words_) && Word(l.word)) {
        out->kind = l.kind;
        out->b = l.value;
        return Status::Ok();
      }
    }
    if (c == '-' || c == '+' || c == '.' || std::isdigit(static_cast<unsigned char>(c))) return Number(out);
    return Error(std::string("unexpected character '") + c + "'");
  }

  Status String(std::string* out) {
    const char q = t_[p_];
    const bool triple = t_.substr(p_, 3) == std::string(3, q);
    p_ += triple ? 3 : 1;
    while (true) {
      if (p_ >= t_.size()) return Error("unterminated string");
      char c = t_[p_];
      if (triple ? t_.substr(p_, 3) == std::string(3, q) : c == q) {
        p_ += triple ? 3 : 1;
        return Status::Ok();
      }
      if (!triple && c == '\n') return Error("newline inside a string");
      if (c == '\\') {
        if (p_ + 1 >= t_.size()) return Error("unterminated escape");
        char e = t_[p_ + 1];
        p_ += 2;
        switch (e) {
          case 'n': out->push_back('\n'); break;
          case 't': out->push_back('\t'); break;
          case 'r': out->push_back('\r'); break;
          case '\\': out->push_back('\\'); break;
          case '\'': out->push_back('\''); break;
          case '"': out->push_back('"'); break;
          case '\n': break;  // line continuation
          case 'x': {
            if (p_ + 2 > t_.size()) return Error("bad \\x escape");
            int v = 0;
            for (int k = 0; k < 2; ++k) {
              char h = t_[p_ + k];
              if (!std::isxdigit(static_cast<unsigned char>(h))) return Error("bad \\x escape");
              v = v * 16 + (std::isdigit(static_cast<unsigned char>(h)) ? h - '0' : (std::tolower(h) - 'a' + 10));
            }
            p_ += 2;
            out->push_back(static_cast<char>(v));
            break;
          }
          default:  // Python keeps unknown escapes verbatim
            out->push_back('\\');
            out->push_back(e);
        }
        continue;
      }
      out->push_back(c);
      ++p_;
    }
  }

  Status Number(PyValue* out) {
    size_t start = p_;
    if (t_[p_] == '+' || t_[p_] == '-') ++p_;
    bool is_float = false;
    while (p_ < t_.size()) {
      char c = t_[p_];
      if (std::isdigit(static_cast<unsigned char>(c)) || c == '_') {
        ++p_;
      } else if (c == '.' || c == 'e' || c == 'E') {
        is_float = true;
        ++p_;
        if ((c == 'e' || c == 'E') && p_ < t_.size() && (t_[p_] == '+' || t_[p_] == '-')) ++p_;
      } else {
        break;
      }
    }
    std::string digits = RemoveChars(t_.substr(start, p_ - start), "_");
    if (digits.empty() || digits == "+" || digits == "-") return Error("bad number");
    if (is_float) {
      char* end = nullptr;
      double v = std::strtod(digits.c_str(), &end);
      if (!end || *end != '\0') return Error("bad number '" + digits + "'");
      out->kind = PyValue::Kind::kFloat;
      out->f = v;
    } else {
      long long v = 0;
      if (!ParsePythonInt(digits, &v)) return Error("bad integer '" + digits + "'");
      out->kind = PyValue::Kind::kInt;
      out->i = v;
    }
    return Status::Ok();
  }

  // Skips white space, then takes `c` if it comes next.
  bool Consume(char c) {
    SkipSpace();
    if (p_ >= t_.size() || t_[p_] != c) return false;
    ++p_;
    return true;
  }

  Status Sequence(PyValue* out, char close, PyValue::Kind kind, int depth) {
    ++p_;
    out->kind = kind;
    bool saw_comma = false;
    while (true) {
      if (Consume(close)) {
        // (x) is x, not a tuple.
        if (kind == PyValue::Kind::kTuple && out->items.size() == 1 && !saw_comma) {
          PyValue inner = std::move(out->items[0]);
          *out = std::move(inner);
        }
        return Status::Ok();
      }
      PyValue item;
      BN_RETURN_IF_ERROR(Value(&item, depth + 1));
      out->items.push_back(std::move(item));
      if (Consume(',')) {
        saw_comma = true;
      } else if (p_ >= t_.size() || t_[p_] != close) {
        return Error(std::string("expected ',' or '") + close + "'");
      }
    }
  }

  // After an element of a dict or set: reads ',' or '}' (a trailing comma before '}' is allowed); *done says
  // whether the braces closed.
  Status NextInBraces(const char* what, bool* done) {
    *done = true;
    if (Consume('}')) return Status::Ok();
    if (!Consume(',')) return Error(std::string("expected ',' or '}' in a ") + what);
    *done = Consume('}');
    return Status::Ok();
  }

  Status Braces(PyValue* out, int depth) {
    ++p_;
    if (Consume('}')) {
      out->kind = PyValue::Kind::kDict;
      return Status::Ok();
    }
    PyValue first;
    BN_RETURN_IF_ERROR(Value(&first, depth + 1));
    if (Consume(':')) {
      out->kind = PyValue::Kind::kDict;
      PyValue value;
      BN_RETURN_IF_ERROR(Value(&value, depth + 1));
      out->entries.emplace_back(std::move(first), std::move(value));
      for (bool done = false;;) {
        BN_RETURN_IF_ERROR(NextInBraces("dict", &done));
        if (done) return Status::Ok();
        PyValue key, val;
        BN_RETURN_IF_ERROR(Value(&key, depth + 1));
        if (!Consume(':')) return Error("expected ':' in a dict");
        BN_RETURN_IF_ERROR(Value(&val, depth + 1));
        // Later duplicate keys win, as in Python.
        auto same = std::find_if(out->entries.begin(), out->entries.end(),
                                 [&](auto& e) { return PyRepr(e.first) == PyRepr(key); });
        if (same != out->entries.end())
          same->second = std::move(val);
        else
          out->entries.emplace_back(std::move(key), std::move(val));
      }
    }
    out->kind = PyValue::Kind::kSet;
    out->items.push_back(std::move(first));
    for (bool done = false;;) {
      BN_RETURN_IF_ERROR(NextInBraces("set", &done));
      if (done) return Status::Ok();
      PyValue item;
      BN_RETURN_IF_ERROR(Value(&item, depth + 1));
      out->items.push_back(std::move(item));
    }
  }

  std::string_view t_;
  bool json_words_;
  size_t p_ = 0;
};

// The slice from `open` (a '{') to its matching '}', skipping braces inside quoted strings.
std::string_view BalancedBraces(std::string_view s, size_t open) {
  int depth = 0;
  char quote = 0;
  for (size_t i = open; i < s.size(); ++i) {
    char c = s[i];
    if (quote) {
      if (c == '\\')
        ++i;
      else if (c == quote)
        quote = 0;
      continue;
    }
    if (c == '\'' || c == '"')
      quote = c;
    else if (c == '{')
      ++depth;
    else if (c == '}' && --depth == 0)
      return s.substr(open, i - open + 1);
  }
  return {};
}

}  // namespace

bool ParsePythonInt(std::string_view text, long long* value) {
  size_t b = 0, e = text.size();
  while (b < e && IsPySpace(text[b])) ++b;
  while (e > b && IsPySpace(text[e - 1])) --e;
  std::string_view t = text.substr(b, e - b);
  bool negative = false;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
    negative = t[0] == '-';
    t.remove_prefix(1);
  }
  if (t.empty() || t.front() == '_' || t.back() == '_') return false;
  long long v = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    char c = t[k];
    if (c == '_') {
      if (t[k - 1] == '_') return false;  // Python allows single underscores between digits only
      continue;
    }
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    if (v > 100000000000000000LL) return false;  // far beyond anything a prompt answer means
    v = v * 10 + (c - '0');
  }
  *value = negative ? -v : v;
  return true;
}

Result<std::vector<std::string>> ParsePythonStringList(std::string_view text) {
  PyLiteralParser parser(text, /*json_words=*/false);
  BN_ASSIGN_OR_RETURN(PyValue value, parser.ParseAll());
  if (value.kind != PyValue::Kind::kList && value.kind != PyValue::Kind::kTuple) {
    return ParseError("not a Python list");
  }
  std::vector<std::string> out;
  for (const PyValue& item : value.items) {
    if (item.kind != PyValue::Kind::kStr) return ParseError("list item is not a string");
    out.push_back(item.s);
  }
  return out;
}

// ---------------------------------------------------------------- SHF
const std::string& ShfSystemPrompt(VotePolarity polarity) {
  static const std::string kPositive = ShfPositiveSystemPrompt();
  static const std::string kNegative = ShfNegativeSystemPrompt();
  return polarity == VotePolarity::kPositive ? kPositive : kNegative;
}

std::string ShfClusterOptions(const std::vector<std::vector<std::string>>& clusters) {
  std::string options;
  for (size_t i = 0; i < clusters.size(); ++i) {
    options += "- Cluster " + std::to_string(i + 1) + ": ";
    for (size_t k = 0; k < clusters[i].size(); ++k) {
      if (k) options += ", ";
      options += clusters[i][k];
    }
    options += "\n";
  }
  return options;
}

std::string ShfUserPrompt(const std::vector<std::vector<std::string>>& clusters, std::string_view goal,
                          VotePolarity polarity, std::string_view environment) {
  std::string text = "I observe the following clusters of objects while exploring " + std::string(environment) +
                     ":\n\n" + ShfClusterOptions(clusters) + "\n";
  text += polarity == VotePolarity::kPositive ? "Where should I search next if I am looking for "
                                              : "Where should I avoid spending time searching if I am looking for ";
  text += std::string(goal) + "?";
  return text;
}

std::vector<ChatMessage> ShfMessages(const std::vector<std::vector<std::string>>& clusters, std::string_view goal,
                                     VotePolarity polarity) {
  return {ChatMessage::Text("system", ShfSystemPrompt(polarity)),
          ChatMessage::Text("user", ShfUserPrompt(clusters, goal, polarity))};
}

std::vector<int> ParseShfAnswer(std::string_view completion, const ShfParseOptions& options) {
  if (!options.tolerant) {
    const std::string r = AsciiLower(completion);
    if (r.find("reasoning: ") == std::string::npos) return {};
    const size_t a = r.find("answer:");
    if (a == std::string::npos) return {};
    // split("answer:")[1].split("\n")[0]: up to the next newline or the next "answer:".
    const size_t start = a + 7;
    size_t end = std::min(r.find('\n', start), r.find("answer:", start));
    if (end == std::string::npos) end = r.size();
    const std::string_view line = std::string_view(r).substr(start, end - start);
    std::vector<int> out;
    size_t pos = 0;
    while (true) {
      size_t comma = line.find(',', pos);
      long long v = 0;
      if (!ParsePythonInt(line.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos),
                          &v)) {
        return {};
      }
      out.push_back(static_cast<int>(std::clamp<long long>(v, -1000000, 1000000)));
      if (comma == std::string_view::npos) break;
      pos = comma + 1;
    }
    return out;
  }
  const std::string r = RemoveChars(AsciiLower(completion), "*`#");
  size_t a = r.find("answer");
  while (a != std::string::npos) {
    size_t k = a + 6;
    while (k < r.size() && (r[k] == ' ' || r[k] == '\t')) ++k;
    if (k < r.size() && r[k] == ':') {
      size_t start = k + 1;
      size_t end = r.find('\n', start);
      std::string_view rest =
          std::string_view(r).substr(start, end == std::string::npos ? std::string::npos : end - start);
      std::vector<int> ints = AllIntegers(rest);
      // "Answer:" alone on its line: the numbers are on the next non-empty line.
      while (ints.empty() && end != std::string::npos && rest.find_first_not_of(" \t\r") == std::string_view::npos) {
        start = end + 1;
        end = r.find('\n', start);
        rest = std::string_view(r).substr(start, end == std::string::npos ? std::string::npos : end - start);
        ints = AllIntegers(rest);
      }
      return ints;
    }
    a = r.find("answer", a + 6);
  }
  return {};
}

std::vector<int> CountShfVotes(const std::vector<std::string>& completions, int num_clusters,
                               const ShfParseOptions& options) {
  std::vector<int> votes(static_cast<size_t>(std::max(num_clusters, 0)), 0);
  for (const std::string& c : completions) {
    for (int j : ParseShfAnswer(c, options)) {
      if (j >= 1 && j <= num_clusters) ++votes[static_cast<size_t>(j - 1)];
    }
  }
  return votes;
}

// ---------------------------------------------------------------- DCoN
const std::string& DconSystemPrompt() {
  static const std::string kPrompt = kDconSystemPrompt;
  return kPrompt;
}

std::string InstructNavGoal(std::string_view object_category) {
  const std::string lower = AsciiLower(object_category);
  if (lower == "plant") return "Find the <potted_plant>.";
  if (lower == "tv_monitor") return "Find the <television_set>.";
  return "Find the <" + std::string(object_category) + ">.";
}

std::string PythonStringListRepr(const std::vector<std::string>& items) {
  std::string out = "[";
  for (size_t i = 0; i < items.size(); ++i) {
    if (i) out += ", ";
    out += PyStrRepr(items[i]);
  }
  return out + "]";
}

std::string DconUserPrompt(std::string_view instruct_goal, std::string_view trajectory_summary,
                           const std::vector<std::string>& observed_objects) {
  return "<Navigation Instruction>:" + std::string(instruct_goal) + ", <Previous Plan>:{" +
         std::string(trajectory_summary) +
         "}, <Semantic Clue>:{'observed object': " + PythonStringListRepr(observed_objects) + "}";
}

std::vector<ChatMessage> DconMessages(std::string_view instruct_goal, std::string_view trajectory_summary,
                                      const std::vector<std::string>& observed_objects) {
  return {ChatMessage::Text("system", DconSystemPrompt()),
          ChatMessage::TextPart("user", DconUserPrompt(instruct_goal, trajectory_summary, observed_objects))};
}

Result<DconAnswer> ParseDconAnswer(std::string_view reply, const DconParseOptions& options) {
  std::string text(reply);
  if (options.strip_spaces) text = RemoveChars(text, " ");
  std::string_view slice;
  if (!options.tolerant) {
    const size_t open = text.find('{');
    if (open == std::string::npos) return ParseError("DCoN reply has no '{'");
    const size_t close = text.find('}');
    if (close == std::string::npos) return ParseError("DCoN reply has no '}'");
    // answer[index('{'):index('}')+1] is empty when the first '}' comes before the first '{'.
    slice = close >= open ? std::string_view(text).substr(open, close - open + 1) : std::string_view();
  } else {
    text = ReplaceAll(ReplaceAll(text, "```json", ""), "```", "");
    text = ReplaceAll(text, "**", "");
    size_t anchor = AsciiLower(text).find("answer");
    size_t open = text.find('{', anchor == std::string::npos ? 0 : anchor);
    if (open == std::string::npos) open = text.find('{');
    if (open == std::string::npos) return ParseError("DCoN reply has no '{'");
    slice = BalancedBraces(text, open);
    if (slice.empty()) return ParseError("DCoN reply has no matching '}'");
  }
  PyLiteralParser parser(slice, /*json_words=*/options.tolerant);
  Result<PyValue> value = parser.ParseAll();
  if (!value.ok()) return value.status().With("DCoN answer");
  if (value->kind != PyValue::Kind::kDict) return ParseError("DCoN answer is not a dict");
  std::map<std::string, const PyValue*> keys;
  for (const auto& [k, v] : value->entries) {
    if (k.kind != PyValue::Kind::kStr) continue;
    keys[options.tolerant ? AsciiLower(k.s) : k.s] = &v;
  }
  auto find = [&](const char* name) -> const PyValue* {
    auto it = keys.find(options.tolerant ? AsciiLower(name) : std::string(name));
    return it == keys.end() ? nullptr : it->second;
  };
  const PyValue* action = find("Action");
  const PyValue* landmark = find("Landmark");
  const PyValue* flag = find("Flag");
  if (!action || !landmark || !flag) return ParseError("DCoN answer lacks one of the keys Action, Landmark, Flag");
  DconAnswer out;
  if (const PyValue* reason = find("Reason")) out.reason = PyStr(*reason);
  out.action = PyStr(*action);
  out.landmark = PyStr(*landmark);
  out.flag = PyTruthy(*flag);
  return out;
}

std::string AppendTrajectorySummary(const std::string& summary, const DconAnswer& answer) {
  const std::string step = answer.action + "-" + answer.landmark;
  return summary.empty() ? step : summary + "-" + step;
}

// ---------------------------------------------------------------- intuition
const std::string& IntuitionSystemPrompt() {
  static const std::string kPrompt = kIntuitionSystemPrompt;
  return kPrompt;
}

std::string IntuitionUserPrompt(std::string_view instruct_goal, std::string_view trajectory_summary) {
  // trajectory_summary.split("-")[-2] + "-" + [-1]
  std::vector<std::string_view> pieces;
  size_t pos = 0;
  while (true) {
    size_t dash = trajectory_summary.find('-', pos);
    pieces.push_back(
        trajectory_summary.substr(pos, dash == std::string_view::npos ? std::string_view::npos : dash - pos));
    if (dash == std::string_view::npos) break;
    pos = dash + 1;
  }
  std::string sub = pieces.size() >= 2 ? std::string(pieces[pieces.size() - 2]) + "-" + std::string(pieces.back())
                                       : std::string(trajectory_summary);
  return "<Navigation Instruction>:" + std::string(instruct_goal) + "\n <Sub Instruction>:" + sub;
}

std::vector<ChatMessage> IntuitionMessages(std::string_view instruct_goal, std::string_view trajectory_summary,
                                           std::string image_data_url) {
  return {ChatMessage::Text("system", IntuitionSystemPrompt()),
          ChatMessage::TextAndImage("user", IntuitionUserPrompt(instruct_goal, trajectory_summary),
                                    std::move(image_data_url))};
}

Result<int> ParseIntuitionAnswer(std::string_view reply, const IntuitionParseOptions& options) {
  if (!options.tolerant) {
    const size_t at = reply.find("Judgement: Direction");
    if (at == std::string_view::npos) return ParseError("intuition reply has no 'Judgement: Direction'");
    const std::string rest = RemoveChars(reply.substr(at), " ");
    const size_t last = rest.rfind("Direction");
    long long v = 0;
    if (!ParsePythonInt(std::string_view(rest).substr(last + 9), &v)) {
      return ParseError("intuition reply: no integer right after the last 'Direction'");
    }
    return static_cast<int>(std::clamp<long long>(v, -1000000, 1000000));
  }
  const std::string r = RemoveChars(AsciiLower(reply), "*`#");
  size_t at = r.find("judgement");
  if (at == std::string::npos) at = r.find("judgment");
  if (at == std::string::npos) return ParseError("intuition reply has no 'Judgement'");
  const size_t dir = r.find("direction", at);
  if (dir == std::string::npos) return ParseError("intuition reply has no direction after 'Judgement'");
  size_t k = dir + 9;
  while (k < r.size() && !std::isdigit(static_cast<unsigned char>(r[k])) && r[k] != '\n') ++k;
  std::vector<int> ints = AllIntegers(std::string_view(r).substr(k, 12));
  if (ints.empty() || k >= r.size() || r[k] == '\n') return ParseError("intuition reply: no direction id");
  return ints.front();
}

}  // namespace bn::llm
