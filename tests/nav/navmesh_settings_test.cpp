#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <vector>

#include "src/nav/navmesh_settings.h"
#include "tests/common/error_cases.h"

namespace bn {
namespace {

std::string TmpFile(const std::string& name, const std::string& content) {
  std::filesystem::create_directories(BN_TEST_TMP);
  const std::string path = std::string(BN_TEST_TMP) + "/" + name;
  std::ofstream(path) << content;
  return path;
}

// The 13 float fields in struct order (the .navmesh file's), the first 13 of NavMeshSettingKeys().
constexpr float NavMeshSettings::*kFloatFields[] = {&NavMeshSettings::cell_size_m,
                                                    &NavMeshSettings::cell_height_m,
                                                    &NavMeshSettings::agent_height_m,
                                                    &NavMeshSettings::agent_radius_m,
                                                    &NavMeshSettings::agent_max_climb_m,
                                                    &NavMeshSettings::agent_max_slope_deg,
                                                    &NavMeshSettings::region_min_size,
                                                    &NavMeshSettings::region_merge_size,
                                                    &NavMeshSettings::edge_max_len,
                                                    &NavMeshSettings::edge_max_error,
                                                    &NavMeshSettings::verts_per_poly,
                                                    &NavMeshSettings::detail_sample_dist,
                                                    &NavMeshSettings::detail_sample_max_error};

// Every float field of `s` against `want`, in kFloatFields' order; a failure names the field.
void ExpectFloatFields(const NavMeshSettings& s, const std::array<float, std::size(kFloatFields)>& want) {
  const std::vector<std::string> names = NavMeshSettingKeys();
  for (size_t i = 0; i < want.size(); ++i) EXPECT_FLOAT_EQ(s.*kFloatFields[i], want[i]) << names.at(i);
}

TEST(NavMeshSettings, DefaultsAreHabitatWithTheObjectNavAgent) {
  const NavMeshSettings s;
  ExpectFloatFields(s, {0.05f, 0.2f, 0.88f, 0.18f, 0.2f, 45.f, 20.f, 20.f, 12.f, 1.3f, 6.f, 6.f, 1.f});
  EXPECT_TRUE(s.filter_low_hanging_obstacles && s.filter_ledge_spans && s.filter_walkable_low_height_spans);
  EXPECT_FALSE(s.include_static_objects);
  const NavMeshSettings h = HabitatDefaultNavMeshSettings();
  EXPECT_FLOAT_EQ(h.agent_radius_m, 0.1f);
  EXPECT_FLOAT_EQ(h.agent_height_m, 1.5f);
}

TEST(NavMeshSettings, ReadsHabitatJsonTestFile) {
  const std::string path = std::string(BN_SHARED_DIR) + "/data/third_party/habitat-sim/test_navmeshsettings.json";
  auto s = LoadNavMeshSettings(path);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ExpectFloatFields(*s, {0.0123f, 0.234f, 1.2345f, 0.123f, 0.234f, 34.f, 23.f, 25.f, 23.f, 1.345f, 9.f, 9.f, 2.f});
  EXPECT_FALSE(s->filter_low_hanging_obstacles);
  EXPECT_FALSE(s->filter_ledge_spans);
  EXPECT_FALSE(s->filter_walkable_low_height_spans);
}

TEST(NavMeshSettings, YamlSnakeCaseKeysOverrideDefaults) {
  auto s = ParseNavMeshSettingsYaml("agent_radius_m: 0.1\nagent_height_m: 1.5\nfilter_ledge_spans: false\n", "x.yaml");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_FLOAT_EQ(s->agent_radius_m, 0.1f);
  EXPECT_FLOAT_EQ(s->agent_height_m, 1.5f);
  EXPECT_FALSE(s->filter_ledge_spans);
  EXPECT_FLOAT_EQ(s->cell_size_m, 0.05f);  // untouched default
  EXPECT_TRUE(SettingsMatch(*s, HabitatDefaultNavMeshSettings()) == false);
}

TEST(NavMeshSettings, EmptyYamlKeepsDefaults) {
  auto s = ParseNavMeshSettingsYaml("", "empty.yaml");
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(SettingsMatch(*s, NavMeshSettings()));
}

TEST(NavMeshSettings, UnknownYamlKeyIsAnErrorNamingKeyFileAndLine) {
  const std::string path = TmpFile("unknown_key.yaml", "cell_size_m: 0.05\nagent_radius: 0.2\n");
  auto s = LoadNavMeshSettings(path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("agent_radius"), std::string::npos);
  EXPECT_NE(s.status().message().find(path + ":2"), std::string::npos) << s.status().message();
}

// Settings text that must not parse: YAML or JSON, the file name it is given, the status code where a case checks
// one (kOk: not checked), and what the error names.
struct BadSettings {
  std::string name;
  bool json;
  std::string text;
  std::string file;
  StatusCode code;
  std::vector<std::string> message_has;
};

void PrintTo(const BadSettings& c, std::ostream* os) { *os << c.name; }

const BadSettings kBadSettings[] = {
    {"UnknownJsonKeyIsAnError",
     true,
     R"({"cellSize": 0.05, "agentRadiusM": 0.2})",
     "s.json",
     StatusCode::kOk,
     {"agentRadiusM", "s.json"}},
    {"NegativeCellSizeIsAnErrorNamingTheKey",
     false,
     "cell_size_m: -0.05\n",
     "neg.yaml",
     StatusCode::kInvalidArgument,
     {"cell_size_m", "neg.yaml"}},
    {"SlopeOfNinetyDegreesIsAnError",
     true,
     R"({"agentMaxSlope": 90})",
     "slope.json",
     StatusCode::kOk,
     {"agent_max_slope_deg"}},
    {"FractionalVertsPerPolyIsAnError", false, "verts_per_poly: 5.5\n", "v.yaml", StatusCode::kOk, {"verts_per_poly"}},
    {"NonNumericYamlValueIsAParseError",
     false,
     "agent_height_m: tall\n",
     "h.yaml",
     StatusCode::kParseError,
     {"agent_height_m", "h.yaml:1"}},
    {"JsonBoolAsNumberIsAParseError",
     true,
     R"({"filterLedgeSpans": 1})",
     "b.json",
     StatusCode::kOk,
     {"filterLedgeSpans"}},
    {"YamlThatIsNotAMappingIsAnError", false, "- 1\n- 2\n", "list.yaml", StatusCode::kOk, {"list.yaml"}},
};

class NavMeshSettingsBad : public ::testing::TestWithParam<BadSettings> {};

TEST_P(NavMeshSettingsBad, IsRejected) {
  const BadSettings& c = GetParam();
  auto s = c.json ? ParseNavMeshSettingsJson(c.text, c.file) : ParseNavMeshSettingsYaml(c.text, c.file);
  testing::ExpectErrorHas(s, c.code, c.message_has);
}

INSTANTIATE_TEST_SUITE_P(NavMeshSettings, NavMeshSettingsBad, ::testing::ValuesIn(kBadSettings),
                         testing::CaseName<BadSettings>);

TEST(NavMeshSettings, MissingFileIsNotFound) {
  auto s = LoadNavMeshSettings(std::string(BN_TEST_TMP) + "/does_not_exist.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
}

TEST(NavMeshSettings, YamlAndJsonWritersRoundTrip) {
  NavMeshSettings s;
  s.cell_size_m = 0.0123f;
  s.agent_max_slope_deg = 33.5f;
  s.filter_low_hanging_obstacles = false;
  s.include_static_objects = true;
  auto from_yaml = ParseNavMeshSettingsYaml(NavMeshSettingsToYaml(s), "rt.yaml");
  ASSERT_TRUE(from_yaml.ok()) << from_yaml.status().ToString();
  auto from_json = ParseNavMeshSettingsJson(NavMeshSettingsToJson(s), "rt.json");
  ASSERT_TRUE(from_json.ok()) << from_json.status().ToString();
  EXPECT_TRUE(SettingsMatch(*from_yaml, s));
  EXPECT_TRUE(SettingsMatch(*from_json, s));
  EXPECT_NE(NavMeshSettingsToJson(s).find("\"cellSize\": 0.0123"), std::string::npos);
}

TEST(NavMeshSettings, MatchUsesHabitatTolerance) {
  NavMeshSettings a, b;
  b.agent_radius_m += 5e-6f;
  EXPECT_TRUE(SettingsMatch(a, b));
  b.agent_radius_m += 2e-5f;
  EXPECT_FALSE(SettingsMatch(a, b));
  NavMeshSettings c;
  c.filter_ledge_spans = false;
  EXPECT_FALSE(SettingsMatch(a, c));
}

TEST(NavMeshSettings, SetOneFieldFromText) {
  NavMeshSettings s;
  ASSERT_TRUE(SetNavMeshSetting(&s, "agent_radius_m", "0.25", "--set").ok());
  EXPECT_FLOAT_EQ(s.agent_radius_m, 0.25f);
  ASSERT_TRUE(SetNavMeshSetting(&s, "filter_ledge_spans", "false", "--set").ok());
  EXPECT_FALSE(s.filter_ledge_spans);
  const Status unknown = SetNavMeshSetting(&s, "radius", "0.2", "--set navmesh.radius");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.message().find("'radius'"), std::string::npos);
  EXPECT_FALSE(SetNavMeshSetting(&s, "cell_size_m", "0.05m", "--set").ok());
  EXPECT_FALSE(SetNavMeshSetting(&s, "filter_ledge_spans", "1", "--set").ok());
  EXPECT_EQ(NavMeshSettingKeys().size(), 17u);
  EXPECT_EQ(NavMeshSettingKeys().front(), "cell_size_m");
}

}  // namespace
}  // namespace bn
