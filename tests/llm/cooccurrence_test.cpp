// The co-occurrence table and the backend's answers to the paper's prompts.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "src/llm/cooccurrence.h"
#include "src/llm/prompts.h"
#include "tests/common/error_cases.h"

namespace bn::llm {
namespace {

const std::string kTable = std::string(BN_SOURCE_DIR) + "/configs/cooccurrence.yaml";

const CooccurrenceTable& Table() {
  static const CooccurrenceTable table = [] {
    auto t = CooccurrenceTable::Load(kTable);
    EXPECT_TRUE(t.ok()) << t.status().ToString();
    return *t;
  }();
  return table;
}

// The clusters of the paper's example prompt.
const std::vector<std::vector<std::string>> kPaperClusters = {
    {"sofa", "tv", "speaker"}, {"desk", "chair", "computer"}, {"sink", "microwave", "refrigerator"}};

TEST(CooccurrenceTable, CanonicalNames) {
  const auto& t = Table();
  EXPECT_EQ(t.Canonical("tv_monitor"), "tv");
  EXPECT_EQ(t.Canonical("television_set"), "tv");
  EXPECT_EQ(t.Canonical("Potted Plant"), "plant");
  EXPECT_EQ(t.Canonical("potted_plant"), "plant");
  EXPECT_EQ(t.Canonical("chairs"), "chair");
  EXPECT_EQ(t.Canonical("chest_of_drawers"), "dresser");
  EXPECT_EQ(t.Canonical("gym_equipment"), "gym equipment");
  EXPECT_EQ(t.Canonical("wooden kitchen chair"), "chair");  // the last word
  EXPECT_EQ(t.Canonical("zzyzx"), "");
}

TEST(CooccurrenceTable, RoomWordPullsTheObject) {
  const auto& t = Table();
  const auto& rooms = t.rooms();
  const size_t bathroom = std::find(rooms.begin(), rooms.end(), "bathroom") - rooms.begin();
  const size_t kitchen = std::find(rooms.begin(), rooms.end(), "kitchen") - rooms.begin();
  auto plain = t.RoomWeights("cabinet");
  auto bath = t.RoomWeights("bathroom cabinet");
  ASSERT_TRUE(plain && bath);
  EXPECT_GT((*plain)[kitchen], (*plain)[bathroom]);
  EXPECT_GT((*bath)[bathroom], (*bath)[kitchen]);
  EXPECT_TRUE(t.RoomWeights("kitchen").has_value());  // a bare room name is evidence too
  EXPECT_FALSE(t.RoomWeights("zzyzx").has_value());
}

TEST(CooccurrenceTable, CommonSenseOrdering) {
  const auto& t = Table();
  EXPECT_EQ(t.Affinity("bed", "bed"), 1.0);
  EXPECT_GT(t.Affinity("refrigerator", "knife"), t.Affinity("bed", "knife"));
  EXPECT_GT(t.Affinity("nightstand", "bed"), t.Affinity("stove", "bed"));
  EXPECT_GT(t.Affinity("sink", "toilet"), t.Affinity("sofa", "toilet"));
  EXPECT_GT(t.Affinity("sofa", "tv_monitor"), t.Affinity("toilet", "tv_monitor"));
  const double kitchen = t.ScoreCluster(kPaperClusters[2], "knife").score;
  EXPECT_GT(kitchen, t.ScoreCluster(kPaperClusters[0], "knife").score);
  EXPECT_GT(kitchen, t.ScoreCluster(kPaperClusters[1], "knife").score);
  auto with_goal = t.ScoreCluster({"lamp", "bed"}, "bed");
  EXPECT_TRUE(with_goal.contains_goal);
  EXPECT_EQ(with_goal.score, 1.0);
}

// Tables that must not parse, by what their error names.
const testing::ErrorCase kBadTables[] = {
    {"RejectsUnknownRoom", "rooms: [kitchen]\nobjects:\n  stove: {kichen: 1}\n", {"bad.yaml: line 3", "'kichen'"}},
    {"RejectsWeightAboveOne", "rooms: [kitchen]\nobjects:\n  stove: {kitchen: 1.5}\n", {"outside [0, 1]"}},
    {"RejectsAliasToUnknownObject",
     "rooms: [kitchen]\nobjects:\n  stove: {kitchen: 1}\naliases:\n  oven: range\n",
     {"'range'"}},
    {"RejectsUnknownKey", "rooms: [kitchen]\nobjects:\n  stove: {kitchen: 1}\nroms: []\n", {"'roms'"}},
    {"RejectsObjectWithoutRooms", "rooms: [kitchen]\nobjects:\n  stove: {kitchen: 0}\n", {"positive weight"}},
};

class CooccurrenceTableBad : public ::testing::TestWithParam<testing::ErrorCase> {};

TEST_P(CooccurrenceTableBad, IsRejected) {
  testing::ExpectErrorHas(CooccurrenceTable::Parse(GetParam().input, "bad.yaml"), GetParam().message_has);
}

INSTANTIATE_TEST_SUITE_P(CooccurrenceTable, CooccurrenceTableBad, ::testing::ValuesIn(kBadTables),
                         testing::CaseName<testing::ErrorCase>);

TEST(PromptReading, BothClusterFormats) {
  auto code = ReadShfPrompt(ShfMessages(kPaperClusters, "knife", VotePolarity::kPositive));
  ASSERT_TRUE(code.ok()) << code.status().ToString();
  EXPECT_EQ(code->clusters, kPaperClusters);
  EXPECT_EQ(code->goal, "knife");
  EXPECT_FALSE(code->negative);
  // The paper's example writes "1. sofa, tv, speaker" and asks about "a knife".
  std::vector<ChatMessage> paper = {
      ChatMessage::Text("user",
                        "I observe the following clusters of objects while exploring a house:\n\n1. sofa, tv, speaker\n"
                        "2. desk, chair, computer\n3. sink, microwave, refrigerator\n\n"
                        "Where should I avoid spending time searching if I am looking for a knife?")};
  auto p = ReadShfPrompt(paper);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->clusters, kPaperClusters);
  EXPECT_EQ(p->goal, "knife");
  EXPECT_TRUE(p->negative);
}

TEST(PromptReading, Classify) {
  EXPECT_EQ(ClassifyPrompt(ShfMessages(kPaperClusters, "bed", VotePolarity::kPositive)), PromptKind::kShfPositive);
  EXPECT_EQ(ClassifyPrompt(ShfMessages(kPaperClusters, "bed", VotePolarity::kNegative)), PromptKind::kShfNegative);
  EXPECT_EQ(ClassifyPrompt(DconMessages("Find the <bed>.", "", {"sofa"})), PromptKind::kDcon);
  EXPECT_EQ(ClassifyPrompt(IntuitionMessages("Find the <bed>.", "Explore-sofa", "data:image/jpeg;base64,AA==")),
            PromptKind::kIntuition);
  EXPECT_EQ(ClassifyPrompt({ChatMessage::Text("user", "hello")}), PromptKind::kUnknown);
}

CooccurrenceBackend Backend(double markdown_rate = 0) {
  CooccurrenceBackend::Options o;
  o.markdown_rate = markdown_rate;
  return CooccurrenceBackend(Table(), o);
}

TEST(Backend, AnswersThePaperExampleLikeThePaper) {
  auto backend = Backend();
  CounterRng rng(1, 2, 3);
  const std::string pos = backend.Complete(ShfMessages(kPaperClusters, "knife", VotePolarity::kPositive), 0.0, rng);
  EXPECT_EQ(ParseShfAnswer(pos), std::vector<int>({3})) << pos;
  EXPECT_NE(pos.find("kitchen"), std::string::npos);
  const std::string neg = backend.Complete(ShfMessages(kPaperClusters, "knife", VotePolarity::kNegative), 0.0, rng);
  EXPECT_EQ(ParseShfAnswer(neg), std::vector<int>({1, 2})) << neg;
}

TEST(Backend, SamplingIsSeededAndConcentrated) {
  auto backend = Backend();
  const auto messages = ShfMessages(kPaperClusters, "knife", VotePolarity::kPositive);
  std::vector<std::string> samples;
  for (uint64_t i = 0; i < 40; ++i) {
    CounterRng a(7, 99, i), b(7, 99, i);
    const std::string x = backend.Complete(messages, 1.0, a);
    EXPECT_EQ(x, backend.Complete(messages, 1.0, b));  // a pure function of the stream
    samples.push_back(x);
  }
  const std::vector<int> votes = CountShfVotes(samples, 3);
  EXPECT_GT(votes[2], 30);            // the kitchen wins most samples at T = 1
  EXPECT_GT(votes[0] + votes[1], 0);  // but not all: it is a sample
}

TEST(Backend, MarkdownRepliesAreDroppedByTheStrictParser) {
  auto backend = Backend(1.0);
  CounterRng rng(1, 1, 1);
  const std::string reply = backend.Complete(ShfMessages(kPaperClusters, "knife", VotePolarity::kPositive), 0.0, rng);
  EXPECT_TRUE(ParseShfAnswer(reply).empty()) << reply;
  EXPECT_EQ(ParseShfAnswer(reply, ShfParseOptions{true}), std::vector<int>({3}));
}

TEST(Backend, DconFlagsAnObservedGoal) {
  auto backend = Backend();
  CounterRng rng(1, 1, 1);
  const std::string reply =
      backend.Complete(DconMessages(InstructNavGoal("tv_monitor"), "", {"sofa", "tv", "lamp"}), 0.0, rng);
  auto a = ParseDconAnswer(reply);
  ASSERT_TRUE(a.ok()) << reply;
  EXPECT_TRUE(a->flag);
  EXPECT_EQ(a->landmark, "tv");
}

TEST(Backend, DconPicksARelatedLandmarkNotRecentlyUsed) {
  auto backend = Backend();
  CounterRng rng(1, 1, 1);
  const auto messages = DconMessages(InstructNavGoal("bed"), "", {"stove", "nightstand", "toilet"});
  auto a = ParseDconAnswer(backend.Complete(messages, 0.0, rng));
  ASSERT_TRUE(a.ok());
  EXPECT_FALSE(a->flag);
  EXPECT_EQ(a->landmark, "nightstand");
  auto b = ParseDconAnswer(backend.Complete(
      DconMessages(InstructNavGoal("bed"), "Approach-nightstand", {"stove", "nightstand", "toilet"}), 0.0, rng));
  ASSERT_TRUE(b.ok());
  EXPECT_NE(b->landmark, "nightstand");
  auto empty = ParseDconAnswer(backend.Complete(DconMessages(InstructNavGoal("bed"), "", {}), 0.0, rng));
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->action, "Explore");
}

TEST(Backend, IntuitionAnswersADirection) {
  auto backend = Backend();
  CounterRng rng(1, 1, 1);
  const auto messages = IntuitionMessages(InstructNavGoal("bed"), "Explore-nightstand", "data:image/jpeg;base64,AA==");
  auto d = ParseIntuitionAnswer(backend.Complete(messages, 0.0, rng));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(*d, 1);
  std::set<int> seen;
  for (uint64_t i = 0; i < 50; ++i) {
    CounterRng r(3, 4, i);
    auto x = ParseIntuitionAnswer(backend.Complete(messages, 1.0, r));
    ASSERT_TRUE(x.ok());
    EXPECT_EQ(*x % 2, 1);  // only the odd views are in the panorama
    seen.insert(*x);
  }
  EXPECT_GT(seen.size(), 3u);
}

}  // namespace
}  // namespace bn::llm
