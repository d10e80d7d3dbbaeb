// The paper's prompts (verbatim against the paper text) and the reply parsers on real-looking replies.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "src/llm/prompts.h"

namespace bn::llm {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The four promptblocks of Appendix D, evaluated as the Python literals they are.
std::vector<std::string> PaperPrompts() {
  const std::string text = ReadFile(std::string(BN_SHARED_DIR) + "/paper/000_f6b922f7b59540cf.txt");
  std::vector<std::string> out;
  const std::string open = "\\begin{promptblock}\n", close = "\n\\end{promptblock}";
  size_t pos = 0;
  while ((pos = text.find(open, pos)) != std::string::npos) {
    const size_t start = pos + open.size();
    const size_t end = text.find(close, start);
    std::string block = text.substr(start, end - start);
    if (block.rfind("\"\"\"", 0) == 0) {
      out.push_back(block.substr(3, block.size() - 6));
    } else {
      block = block.substr(1, block.size() - 2);  // the surrounding quotes
      std::string s;
      for (size_t i = 0; i < block.size(); ++i) {
        if (block[i] == '\\' && i + 1 < block.size() && block[i + 1] == '\n') {
          ++i;
          continue;
        }
        if (block[i] == '\\' && i + 1 < block.size() && block[i + 1] == '"') {
          s += '"';
          ++i;
          continue;
        }
        s += block[i];
      }
      out.push_back(s);
    }
    pos = end;
  }
  return out;
}

TEST(Prompts, SystemPromptsAreVerbatimFromThePaper) {
  const std::vector<std::string> paper = PaperPrompts();
  ASSERT_EQ(paper.size(), 4u);
  EXPECT_EQ(DconSystemPrompt(), paper[0]);
  EXPECT_EQ(IntuitionSystemPrompt(), paper[1]);
  EXPECT_EQ(ShfSystemPrompt(VotePolarity::kPositive), paper[2]);
  EXPECT_EQ(ShfSystemPrompt(VotePolarity::kNegative), paper[3]);
  // Python's backslash continuation joins lines without a space.
  EXPECT_NE(DconSystemPrompt().find("indoor environment.And you"), std::string::npos);
  EXPECT_NE(IntuitionSystemPrompt().find("follow \"Thinking Process\" and \"Judgement\""), std::string::npos);
}

TEST(Prompts, ShfUserPromptMatchesTheCodeTemplate) {
  const std::vector<std::vector<std::string>> clusters = {{"sofa", "tv", "speaker"}, {"sink"}};
  EXPECT_EQ(ShfUserPrompt(clusters, "tv_monitor", VotePolarity::kPositive),
            "I observe the following clusters of objects while exploring a house:\n\n"
            "- Cluster 1: sofa, tv, speaker\n- Cluster 2: sink\n\n"
            "Where should I search next if I am looking for tv_monitor?");
  EXPECT_EQ(ShfUserPrompt(clusters, "bed", VotePolarity::kNegative),
            "I observe the following clusters of objects while exploring a house:\n\n"
            "- Cluster 1: sofa, tv, speaker\n- Cluster 2: sink\n\n"
            "Where should I avoid spending time searching if I am looking for bed?");
  auto messages = ShfMessages(clusters, "bed", VotePolarity::kNegative);
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_EQ(messages[0].role, "system");
  EXPECT_EQ(messages[0].text, ShfSystemPrompt(VotePolarity::kNegative));
  EXPECT_TRUE(messages[1].parts.empty());
}

TEST(ShfParse, PlainAnswers) {
  EXPECT_EQ(ParseShfAnswer("Reasoning: Cluster 3 looks like a kitchen.\nAnswer: 3"), std::vector<int>({3}));
  EXPECT_EQ(ParseShfAnswer("Reasoning: two rooms fit.\nAnswer: 1,2"), std::vector<int>({1, 2}));
  EXPECT_EQ(ParseShfAnswer("Reasoning: two rooms fit.\nAnswer: 1, 2\n"), std::vector<int>({1, 2}));
  EXPECT_EQ(ParseShfAnswer("REASONING: upper case.\nANSWER: 2"), std::vector<int>({2}));
  EXPECT_EQ(ParseShfAnswer("Reasoning: windows line ends.\r\nAnswer: 4\r\n"), std::vector<int>({4}));
  EXPECT_EQ(ParseShfAnswer("Reasoning: repeated.\nAnswer: 3,3"), std::vector<int>({3, 3}));
}

TEST(ShfParse, StrictDropsWhatTheCodeDrops) {
  ShfParseOptions strict;
  ShfParseOptions tolerant{true};
  const std::string markdown = "**Reasoning:** Cluster 2 is a bedroom.\n\n**Answer:** 2";
  EXPECT_TRUE(ParseShfAnswer(markdown, strict).empty());
  EXPECT_EQ(ParseShfAnswer(markdown, tolerant), std::vector<int>({2}));
  EXPECT_TRUE(ParseShfAnswer("Answer: 3", strict).empty());  // no "reasoning: "
  EXPECT_EQ(ParseShfAnswer("Answer: 3", tolerant), std::vector<int>({3}));
  EXPECT_TRUE(ParseShfAnswer("Reasoning: kitchen.\nAnswer: 3.", strict).empty());
  EXPECT_EQ(ParseShfAnswer("Reasoning: kitchen.\nAnswer: 3.", tolerant), std::vector<int>({3}));
  EXPECT_TRUE(ParseShfAnswer("Reasoning: kitchen.\nAnswer: cluster 3", strict).empty());
  EXPECT_EQ(ParseShfAnswer("Reasoning: kitchen.\nAnswer: cluster 3", tolerant), std::vector<int>({3}));
  EXPECT_TRUE(ParseShfAnswer("Reasoning: nothing fits.\nAnswer: ", strict).empty());
  EXPECT_TRUE(ParseShfAnswer("Reasoning: next line.\nAnswer:\n2", strict).empty());
  EXPECT_EQ(ParseShfAnswer("Reasoning: next line.\nAnswer:\n2", tolerant), std::vector<int>({2}));
  // The first "answer:" wins, even inside the reasoning.
  EXPECT_TRUE(ParseShfAnswer("Reasoning: my answer: 2 is wrong.\nAnswer: 3", strict).empty());
}

TEST(ShfParse, GarbageGivesNoVotes) {
  for (const char* text : {"", "I am not able to help with that.", "Reasoning: \nAnswer: one", "{\"answer\": 3}",
                           "Reasoning: x\nAnswer: 1;2"}) {
    EXPECT_TRUE(ParseShfAnswer(text).empty()) << text;
  }
  EXPECT_TRUE(ParseShfAnswer("I am not able to help with that.", ShfParseOptions{true}).empty());
}

TEST(ShfParse, CountVotesDropsOutOfRangeAndUsesAllCompletions) {
  const std::vector<std::string> completions = {"Reasoning: a\nAnswer: 1", "Reasoning: b\nAnswer: 1,3",
                                                "Reasoning: c\nAnswer: 7", "garbage", "Reasoning: d\nAnswer: 0"};
  EXPECT_EQ(CountShfVotes(completions, 3), std::vector<int>({2, 0, 1}));
  EXPECT_EQ(CountShfVotes({}, 2), std::vector<int>({0, 0}));
}

TEST(Dcon, UserPromptAndGoalTranslation) {
  EXPECT_EQ(InstructNavGoal("plant"), "Find the <potted_plant>.");
  EXPECT_EQ(InstructNavGoal("tv_monitor"), "Find the <television_set>.");
  EXPECT_EQ(InstructNavGoal("chair"), "Find the <chair>.");
  EXPECT_EQ(DconUserPrompt("Find the <chair>.", "Explore-bed", {"bed", "tv_monitor", "bed"}),
            "<Navigation Instruction>:Find the <chair>., <Previous Plan>:{Explore-bed}, "
            "<Semantic Clue>:{'observed object': ['bed', 'tv_monitor', 'bed']}");
  EXPECT_EQ(PythonStringListRepr({"it's", "a\\b"}), "[\"it's\", 'a\\\\b']");
  auto messages = DconMessages("Find the <chair>.", "", {});
  ASSERT_EQ(messages.size(), 2u);
  ASSERT_EQ(messages[1].parts.size(), 1u);  // user content is a one-part array, as gpt_response sends it
  EXPECT_EQ(messages[1].parts[0].text,
            "<Navigation Instruction>:Find the <chair>., <Previous Plan>:{}, "
            "<Semantic Clue>:{'observed object': []}");
}

TEST(Dcon, StripsSpacesLikeTheCode) {
  const std::string reply =
      "Answer={'Reason':'The sofa is often near the television', 'Action':'Move Forward', "
      "'Landmark':'potted plant', 'Flag':False}";
  auto a = ParseDconAnswer(reply);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->action, "MoveForward");
  EXPECT_EQ(a->landmark, "pottedplant");
  EXPECT_EQ(a->reason, "Thesofaisoftennearthetelevision");
  EXPECT_FALSE(a->flag);
  DconParseOptions keep;
  keep.strip_spaces = false;
  auto b = ParseDconAnswer(reply, keep);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->action, "Move Forward");
  EXPECT_EQ(b->landmark, "potted plant");
  EXPECT_EQ(b->reason, "The sofa is often near the television");
}

TEST(Dcon, FlagIsPythonTruthiness) {
  auto parse = [](const std::string& flag) {
    auto a = ParseDconAnswer("Answer={'Action':'Explore','Landmark':'bed','Flag':" + flag + "}");
    EXPECT_TRUE(a.ok()) << flag;
    return a.ok() && a->flag;
  };
  EXPECT_TRUE(parse("True"));
  EXPECT_FALSE(parse("False"));
  EXPECT_FALSE(parse("None"));
  EXPECT_FALSE(parse("0"));
  EXPECT_TRUE(parse("'False'"));  // a non-empty string is truthy: bool('False') is True in the code
  EXPECT_FALSE(parse("''"));
}

TEST(Dcon, NoneActionPrintsAsNone) {
  auto a = ParseDconAnswer("Answer={'Reason':None,'Action':None,'Landmark':\"sofa\",'Flag':True}");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->action, "None");
  EXPECT_EQ(a->reason, "None");
  EXPECT_EQ(a->landmark, "sofa");
  EXPECT_EQ(AppendTrajectorySummary("", *a), "None-sofa");
  EXPECT_EQ(AppendTrajectorySummary("Explore-bed", *a), "Explore-bed-None-sofa");
}

TEST(Dcon, MarkdownJsonOnlyInTolerantMode) {
  const std::string reply =
      "Here is my plan:\n```json\n{\"Reason\": \"beds are in bedrooms\", \"Action\": \"Explore\", "
      "\"Landmark\": \"bed\", \"Flag\": false}\n```";
  EXPECT_FALSE(ParseDconAnswer(reply).ok());  // `false` is not a Python literal
  DconParseOptions tolerant;
  tolerant.tolerant = true;
  auto a = ParseDconAnswer(reply, tolerant);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->action, "Explore");
  EXPECT_FALSE(a->flag);
  EXPECT_EQ(a->reason, "bedsareinbedrooms");
}

TEST(Dcon, BraceInsideTheReasonBreaksStrictParsing) {
  const std::string reply = "Answer={'Reason':'a}b', 'Action':'Explore', 'Landmark':'bed', 'Flag':True}";
  EXPECT_FALSE(ParseDconAnswer(reply).ok());  // the code cuts at the first '}'
  DconParseOptions tolerant;
  tolerant.tolerant = true;
  auto a = ParseDconAnswer(reply, tolerant);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->reason, "a}b");
  EXPECT_TRUE(a->flag);
}

TEST(Dcon, RejectsGarbage) {
  EXPECT_FALSE(ParseDconAnswer("I cannot help with that.").ok());
  EXPECT_FALSE(ParseDconAnswer("Answer={'Action':'Explore','Landmark':'bed'}").ok());  // no Flag
  EXPECT_FALSE(ParseDconAnswer("} Answer={'Action':'Explore','Landmark':'bed','Flag':True}").ok());
  EXPECT_FALSE(ParseDconAnswer("Answer={'Action':Explore,'Landmark':'bed','Flag':True}").ok());  // bare name
  EXPECT_FALSE(ParseDconAnswer("Answer={'Explore','bed'}").ok());                                // a set, not a dict
  EXPECT_FALSE(ParseDconAnswer("Answer={'Action':'Expl\nore','Landmark':'bed','Flag':True}").ok());
}

TEST(Intuition, UserPromptTakesTheLastPlanStep) {
  EXPECT_EQ(IntuitionUserPrompt("Find the <chair>.", "Explore-bed-Approach-sofa"),
            "<Navigation Instruction>:Find the <chair>.\n <Sub Instruction>:Approach-sofa");
  auto m = IntuitionMessages("Find the <chair>.", "Explore-bed", JpegDataUrl("\xff\xd8\xff"));
  ASSERT_EQ(m.size(), 2u);
  ASSERT_EQ(m[1].parts.size(), 2u);
  EXPECT_EQ(m[1].parts[1].kind, ContentPart::Kind::kImageUrl);
  EXPECT_EQ(m[1].parts[1].image_url, "data:image/jpeg;base64,/9j/");
  EXPECT_EQ(m[1].ImageCount(), 1);
}

TEST(Intuition, ParsesLikeTheCode) {
  auto parse = [](const std::string& s, bool tolerant = false) {
    return ParseIntuitionAnswer(s, IntuitionParseOptions{tolerant});
  };
  ASSERT_TRUE(parse("Thinking Process: the bed is ahead.\nJudgement: Direction 3").ok());
  EXPECT_EQ(*parse("Thinking Process: the bed is ahead.\nJudgement: Direction 3"), 3);
  EXPECT_EQ(*parse("Judgement: Direction 11\n"), 11);
  EXPECT_EQ(*parse("Judgement: Direction 1 or Direction 3"), 3);  // int after the last "Direction"
  EXPECT_FALSE(parse("Judgement: Direction 3. It shows a bed.").ok());
  EXPECT_EQ(*parse("Judgement: Direction 3. It shows a bed.", true), 3);
  EXPECT_FALSE(parse("**Judgement:** Direction 5").ok());
  EXPECT_EQ(*parse("**Judgement:** Direction 5", true), 5);
  EXPECT_FALSE(parse("Judgment: Direction 9").ok());
  EXPECT_EQ(*parse("Judgment: Direction 9", true), 9);
  EXPECT_FALSE(parse("Judgement: Stop").ok());
  EXPECT_FALSE(parse("Judgement: Stop", true).ok());
  EXPECT_FALSE(parse("I would go left.", true).ok());
}

TEST(PythonInt, AcceptsWhatIntAccepts) {
  long long v = 0;
  EXPECT_TRUE(ParsePythonInt(" 3 ", &v));
  EXPECT_EQ(v, 3);
  EXPECT_TRUE(ParsePythonInt("+3\n", &v));
  EXPECT_EQ(v, 3);
  EXPECT_TRUE(ParsePythonInt("-1", &v));
  EXPECT_EQ(v, -1);
  EXPECT_TRUE(ParsePythonInt("1_0", &v));
  EXPECT_EQ(v, 10);
  for (const char* bad : {"", " ", "3.", "1__0", "_1", "1_", "0x3", "3 4", "+"}) {
    EXPECT_FALSE(ParsePythonInt(bad, &v)) << "'" << bad << "'";
  }
}

TEST(PythonList, ParsesStringLists) {
  auto list = ParsePythonStringList("['chair', \"it's\", 'a' 'b']");
  ASSERT_TRUE(list.ok());
  EXPECT_EQ(*list, std::vector<std::string>({"chair", "it's", "ab"}));
  EXPECT_FALSE(ParsePythonStringList("['chair', 3]").ok());
  EXPECT_FALSE(ParsePythonStringList("{'chair'}").ok());
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
}

}  // namespace
}  // namespace bn::llm
