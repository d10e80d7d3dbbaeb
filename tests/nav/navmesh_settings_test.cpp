#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "src/nav/navmesh_settings.h"

namespace bn {
namespace {

std::string TmpFile(const std::string& name, const std::string& content) {
  std::filesystem::create_directories(BN_TEST_TMP);
  const std::string path = std::string(BN_TEST_TMP) + "/" + name;
  std::ofstream(path) << content;
  return path;
}

TEST(NavMeshSettings, DefaultsAreHabitatWithTheObjectNavAgent) {
  const NavMeshSettings s;
  EXPECT_FLOAT_EQ(s.cell_size_m, 0.05f);
  EXPECT_FLOAT_EQ(s.cell_height_m, 0.2f);
  EXPECT_FLOAT_EQ(s.agent_height_m, 0.88f);
  EXPECT_FLOAT_EQ(s.agent_radius_m, 0.18f);
  EXPECT_FLOAT_EQ(s.agent_max_climb_m, 0.2f);
  EXPECT_FLOAT_EQ(s.agent_max_slope_deg, 45.f);
  EXPECT_FLOAT_EQ(s.region_min_size, 20.f);
  EXPECT_FLOAT_EQ(s.region_merge_size, 20.f);
  EXPECT_FLOAT_EQ(s.edge_max_len, 12.f);
  EXPECT_FLOAT_EQ(s.edge_max_error, 1.3f);
  EXPECT_FLOAT_EQ(s.verts_per_poly, 6.f);
  EXPECT_FLOAT_EQ(s.detail_sample_dist, 6.f);
  EXPECT_FLOAT_EQ(s.detail_sample_max_error, 1.f);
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
  EXPECT_FLOAT_EQ(s->cell_size_m, 0.0123f);
  EXPECT_FLOAT_EQ(s->cell_height_m, 0.234f);
  EXPECT_FLOAT_EQ(s->agent_height_m, 1.2345f);
  EXPECT_FLOAT_EQ(s->agent_radius_m, 0.123f);
  EXPECT_FLOAT_EQ(s->agent_max_climb_m, 0.234f);
  EXPECT_FLOAT_EQ(s->agent_max_slope_deg, 34.f);
  EXPECT_FLOAT_EQ(s->region_min_size, 23.f);
  EXPECT_FLOAT_EQ(s->region_merge_size, 25.f);
  EXPECT_FLOAT_EQ(s->edge_max_len, 23.f);
  EXPECT_FLOAT_EQ(s->edge_max_error, 1.345f);
  EXPECT_FLOAT_EQ(s->verts_per_poly, 9.f);
  EXPECT_FLOAT_EQ(s->detail_sample_dist, 9.f);
  EXPECT_FLOAT_EQ(s->detail_sample_max_error, 2.f);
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

TEST(NavMeshSettings, UnknownJsonKeyIsAnError) {
  auto s = ParseNavMeshSettingsJson(R"({"cellSize": 0.05, "agentRadiusM": 0.2})", "s.json");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("agentRadiusM"), std::string::npos);
  EXPECT_NE(s.status().message().find("s.json"), std::string::npos);
}

TEST(NavMeshSettings, NegativeCellSizeIsAnErrorNamingTheKey) {
  auto s = ParseNavMeshSettingsYaml("cell_size_m: -0.05\n", "neg.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("cell_size_m"), std::string::npos);
  EXPECT_NE(s.status().message().find("neg.yaml"), std::string::npos);
}

TEST(NavMeshSettings, SlopeOfNinetyDegreesIsAnError) {
  auto s = ParseNavMeshSettingsJson(R"({"agentMaxSlope": 90})", "slope.json");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("agent_max_slope_deg"), std::string::npos);
}

TEST(NavMeshSettings, FractionalVertsPerPolyIsAnError) {
  auto s = ParseNavMeshSettingsYaml("verts_per_poly: 5.5\n", "v.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("verts_per_poly"), std::string::npos);
}

TEST(NavMeshSettings, NonNumericYamlValueIsAParseError) {
  auto s = ParseNavMeshSettingsYaml("agent_height_m: tall\n", "h.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kParseError);
  EXPECT_NE(s.status().message().find("agent_height_m"), std::string::npos);
  EXPECT_NE(s.status().message().find("h.yaml:1"), std::string::npos);
}

TEST(NavMeshSettings, JsonBoolAsNumberIsAParseError) {
  auto s = ParseNavMeshSettingsJson(R"({"filterLedgeSpans": 1})", "b.json");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("filterLedgeSpans"), std::string::npos);
}

TEST(NavMeshSettings, YamlThatIsNotAMappingIsAnError) {
  auto s = ParseNavMeshSettingsYaml("- 1\n- 2\n", "list.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("list.yaml"), std::string::npos);
}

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
