// Config loading: the shipped table parses, and each kind of bad input is rejected with a message that
// names the file, the line and the field.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "src/gen/house_config.h"
#include "tests/common/error_cases.h"

namespace bn {
namespace {

const std::string kConfigPath = std::string(BN_SOURCE_DIR) + "/configs/house_rooms.yaml";

// A small valid config; tests break one thing at a time.
std::string Valid(const std::string& extra_object = "", const std::string& house_extra = "",
                  const std::string& rooms = "[3, 4]") {
  return "house:\n"
         "  rooms: " +
         rooms + "\n" + house_extra +
         "room_types:\n"
         "  - name: living_room\n"
         "    zone: public\n"
         "    area_m2: [15, 20]\n"
         "    min_side_m: 3\n"
         "    count: [1, 1]\n"
         "    objects:\n"
         "      - {category: sofa, place: wall}\n" +
         extra_object +
         "  - name: bedroom\n"
         "    zone: private\n"
         "    area_m2: [9, 12]\n"
         "    count: [1, 2]\n"
         "    objects:\n"
         "      - {category: bed, place: wall}\n"
         "  - name: bathroom\n"
         "    zone: private\n"
         "    leaf: true\n"
         "    area_m2: [4, 6]\n"
         "    min_side_m: 1.6\n"
         "    count: [1, 1]\n";
}

void ExpectError(const std::string& yaml, const std::string& needle) {
  Result<HouseConfig> c = ParseHouseConfig(yaml, "test.yaml");
  ASSERT_FALSE(c.ok()) << "accepted: " << yaml;
  EXPECT_NE(c.status().message().find("test.yaml"), std::string::npos) << c.status().message();
  EXPECT_NE(c.status().message().find(needle), std::string::npos) << c.status().message();
}

TEST(HouseConfig, ShippedTableLoads) {
  Result<HouseConfig> c = LoadHouseConfig(kConfigPath);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->source, kConfigPath);
  EXPECT_EQ(c->rooms.lo, 4);
  EXPECT_EQ(c->rooms.hi, 10);
  for (const char* t : {"living_room", "kitchen", "dining_room", "bedroom", "bathroom", "office", "hallway"}) {
    EXPECT_NE(c->FindRoomType(t), nullptr) << t;
  }
  // Every goal category and at least 12 distractor categories appear in the table.
  std::set<std::string> categories;
  for (const RoomTypeSpec& t : c->room_types) {
    for (const ObjectRule& o : t.objects) categories.insert(o.category);
  }
  for (const std::string& g : GoalCategories()) EXPECT_TRUE(categories.count(g)) << g;
  int distractors = 0;
  for (const std::string& cat : categories) {
    if (std::find(GoalCategories().begin(), GoalCategories().end(), cat) == GoalCategories().end()) ++distractors;
  }
  EXPECT_GE(distractors, 12);
  const RoomTypeSpec* bath = c->FindRoomType("bathroom");
  EXPECT_TRUE(bath->leaf);
  EXPECT_EQ(bath->objects[0].category, "toilet");
  const RoomTypeSpec* dining = c->FindRoomType("dining_room");
  EXPECT_EQ(dining->objects[1].place, PlaceMode::kAround);
  ASSERT_EQ(dining->objects[1].parents.size(), 1u);
  EXPECT_EQ(dining->objects[1].parents[0], "table");
  EXPECT_EQ(dining->objects[1].count.lo, 4);
  EXPECT_EQ(dining->objects[1].count.hi, 6);
}

TEST(HouseConfig, SmallValidConfigParses) {
  Result<HouseConfig> c = ParseHouseConfig(Valid(), "test.yaml");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->room_types.size(), 3u);
  EXPECT_EQ(c->room_types[0].objects[0].model, "sofa");  // model defaults to the category
}

TEST(HouseConfig, FixedFootprintParses) {
  Result<HouseConfig> c = ParseHouseConfig(Valid("", "  fixed_footprint_m: [20, 15]\n"), "test.yaml");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_FLOAT_EQ(c->fixed_footprint_x_m, 20.0f);
  EXPECT_FLOAT_EQ(c->fixed_footprint_z_m, 15.0f);
}

TEST(HouseConfig, MissingFileIsNotFound) {
  Result<HouseConfig> c = LoadHouseConfig("/nonexistent/house_rooms.yaml");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kNotFound);
  EXPECT_NE(c.status().message().find("/nonexistent/house_rooms.yaml"), std::string::npos);
}

TEST(HouseConfig, LineNumberInError) {
  // The bad entry is on line 11 of the text.
  Result<HouseConfig> c = ParseHouseConfig(Valid("      - {category: plant, place: floating}\n"), "test.yaml");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("test.yaml:11:"), std::string::npos) << c.status().message();
}

// Configs with one thing broken, and what the error (which also names test.yaml) must say.
const testing::ErrorCase kBadConfigs[] = {
    {"FixedFootprintNeedsBothSides", Valid("", "  fixed_footprint_m: [20, 0]\n"), {"house.fixed_footprint_m"}},
    {"YamlSyntaxErrorNamesLine", "house:\n  rooms: [4, 10\nroom_types: []\n", {"test.yaml:"}},
    {"UnknownHouseKey", Valid("", "  room_count: 5\n"), {"house.room_count: unknown key"}},
    {"UnknownObjectKey",
     Valid("      - {category: plant, place: corner, cout: 2}\n"),
     {"objects[1].cout: unknown key"}},
    {"UnknownModel", Valid("      - {category: piano, place: wall}\n"), {"unknown model 'piano'"}},
    {"UnknownPlace", Valid("      - {category: plant, place: floating}\n"), {"unknown place 'floating'"}},
    {"PlaceDoesNotFitModel", Valid("      - {category: picture, place: wall}\n"), {"cannot be placed 'wall'"}},
    {"ParentNotPlacedEarlier",
     Valid("      - {category: chair, place: around, on: table}\n"),
     {"parent 'table' is not placed by an earlier rule"}},
    {"ParentMissingForOn", Valid("      - {category: tv_monitor, place: on}\n"), {"needs 'on'"}},
    {"ProbabilityOutOfRange",
     Valid("      - {category: plant, prob: 1.5, place: corner}\n"),
     {"prob: must be in [0, 1]"}},
    {"RangeLoAboveHi", Valid("      - {category: plant, count: [3, 1], place: corner}\n"), {"count: lo > hi"}},
    {"MissingCategory", Valid("      - {place: corner}\n"), {"missing 'category'"}},
    {"DoorNarrowerThanAgent", Valid("", "  door_width_m: [0.3, 0.5]\n"), {"door_width_m"}},
    {"MinimumRoomsExceedMaximum", Valid("", "", "[2, 2]"), {"house.rooms"}},
    {"NonLeafRoomRequired",
     "room_types:\n"
     "  - {name: bathroom, zone: private, leaf: true, area_m2: [4, 6], min_side_m: 1.6, count: [4, 4]}\n",
     {"non-leaf"}},
};

class HouseConfigBad : public ::testing::TestWithParam<testing::ErrorCase> {};

TEST_P(HouseConfigBad, IsRejected) {
  for (const std::string& needle : GetParam().message_has) ExpectError(GetParam().input, needle);
}

INSTANTIATE_TEST_SUITE_P(HouseConfig, HouseConfigBad, ::testing::ValuesIn(kBadConfigs),
                         testing::CaseName<testing::ErrorCase>);

}  // namespace
}  // namespace bn
