// Episode files written by someone else: nothing in them may crash the reader or wrap silently.
#include <gtest/gtest.h>

#include <string>

#include "src/core/json_depth.h"
#include "src/data/episode.h"
#include "src/data/episode_io.h"
#include "src/data/gzip.h"
#include "tests/data/test_util.h"

namespace bn {
namespace {

std::string Nested(int depth) { return std::string(static_cast<size_t>(depth), '[') + std::string(static_cast<size_t>(depth), ']'); }

const char kEpisodeHead[] =
    R"({"episode_id": "e0", "scene_id": "s/s.glb", "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1], "object_category": "bed")";

TEST(JsonDepth, CountsBracketsOutsideStrings) {
  EXPECT_EQ(JsonNestingDepth("{}"), 1);
  EXPECT_EQ(JsonNestingDepth(R"({"a": [1, {"b": []}]})"), 4);
  EXPECT_EQ(JsonNestingDepth(R"({"a": "[[[[\"[[["})"), 1);  // brackets and escaped quotes inside a string
  EXPECT_EQ(JsonNestingDepth(Nested(1000)), 1000);
  EXPECT_TRUE(CheckJsonNesting(Nested(kMaxJsonDepth), "x").ok());
  const Status deep = CheckJsonNesting(Nested(kMaxJsonDepth + 1), "file.json");
  EXPECT_EQ(deep.code(), StatusCode::kParseError);
  EXPECT_NE(deep.message().find("file.json: JSON nested deeper than 64 levels"), std::string::npos) << deep.message();
}

// Regression: an unknown key holding a million nested arrays crashed ToRaw/WriteJsonValue (stack overflow).
TEST(HostileEpisodeFile, DeeplyNestedUnknownKeyIsAParseError) {
  Dataset ds;
  const std::string text = std::string(R"({"episodes": [)") + kEpisodeHead + R"(, "extra": )" + Nested(1000000) + "}]}";
  const Status s = ParseDatasetFile(text, "content/s.json.gz", "s", &ds);
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_NE(s.message().find("content/s.json.gz: JSON nested deeper than"), std::string::npos) << s.message();
}

TEST(HostileEpisodeFile, ModeratelyNestedUnknownKeysStillRoundTrip) {
  Dataset ds;
  const std::string text = std::string(R"({"episodes": [)") + kEpisodeHead + R"(, "extra": )" + Nested(50) + "}]}";
  ASSERT_TRUE(ParseDatasetFile(text, "s.json", "s", &ds).ok());
  ASSERT_EQ(ds.episodes.size(), 1u);
  ASSERT_EQ(ds.episodes[0].extra.size(), 1u);
  EXPECT_EQ(JsonNestingDepth(ds.episodes[0].extra[0].second.text), 50);
}

}  // namespace
}  // namespace bn
