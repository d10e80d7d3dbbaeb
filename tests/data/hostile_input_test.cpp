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

std::string Nested(int depth) {
  return std::string(static_cast<size_t>(depth), '[') + std::string(static_cast<size_t>(depth), ']');
}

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

std::string WithGoalId(const std::string& id, const std::string& category_id = "0") {
  return R"({"category_to_task_category_id": {"bed": )" + category_id +
         R"(}, "category_to_scene_annotation_category_id": {"bed": 1}, "goals_by_category": {"s.glb_bed": [{"position": [1, 0, 0], "object_id": )" +
         id +
         R"(, "object_category": "bed", "view_points": [{"agent_state": {"position": [1, 0, 1], "rotation": [0, 0, 0, 1]}}]}]}, "episodes": [)" +
         kEpisodeHead + "}]}";
}

// Regression: a goal object_id of 2^63 + 5 wrapped to a negative id silently.
TEST(HostileEpisodeFile, ObjectIdBeyondInt64IsAParseError) {
  Dataset ds;
  const Status s = ParseDatasetFile(WithGoalId("9223372036854775813"), "s.json", "s", &ds);
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_NE(s.message().find("'object_id' = 9223372036854775813 does not fit a 64-bit integer"), std::string::npos)
      << s.message();
  Dataset closest;
  const std::string info = std::string(R"({"episodes": [)") + kEpisodeHead +
                           R"(, "info": {"closest_goal_object_id": 18446744073709551615}}]})";
  EXPECT_EQ(ParseDatasetFile(info, "s.json", "s", &closest).code(), StatusCode::kParseError);
}

// Ids the simulator narrows to int32 are checked per episode (an error row), not wrapped.
TEST(HostileEpisodeFile, IdsBeyondInt32AreEpisodeErrors) {
  Dataset ds;
  ASSERT_TRUE(ParseDatasetFile(WithGoalId("1099511627776"), "s.json", "s", &ds).ok());
  EXPECT_NE(ValidateEpisode(ds, 0).find("object_id = 1099511627776 is outside [0, 2147483647]"), std::string::npos)
      << ValidateEpisode(ds, 0);
  Dataset category;
  ASSERT_TRUE(ParseDatasetFile(WithGoalId("3", "4294967296"), "s.json", "s", &category).ok());
  EXPECT_NE(ValidateEpisode(category, 0).find("= 4294967296 is outside"), std::string::npos)
      << ValidateEpisode(category, 0);
  Dataset fine;
  ASSERT_TRUE(ParseDatasetFile(WithGoalId("3"), "s.json", "s", &fine).ok());
  EXPECT_EQ(ValidateEpisode(fine, 0), "");
}

}  // namespace
}  // namespace bn
