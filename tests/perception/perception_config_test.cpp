// perception.* keys: the shipped presets load, glee_like is exactly miss_only + fp_only, bad rows and noisy
// keys under the gt detector are errors naming the key and where it was set.
#include <gtest/gtest.h>

#include <string>

#include "src/eval/config.h"
#include "src/eval/perception_setup.h"

namespace bn {
namespace {

std::string Preset(const std::string& name) {
  return std::string(BN_SOURCE_DIR) + "/configs/perception/" + name + ".yaml";
}

TEST(PerceptionConfig, PresetsLoadAsModels) {
  auto gt = LoadConfig(Preset("gt"));
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  EXPECT_FALSE(DetectorEnabled(*gt));
  for (const char* name : {"glee_like", "miss_only", "fp_only"}) {
    auto c = LoadConfig(Preset(name));
    ASSERT_TRUE(c.ok()) << name << ": " << c.status().ToString();
    EXPECT_TRUE(DetectorEnabled(*c));
    auto m = DetectorModelFromConfig(*c);
    ASSERT_TRUE(m.ok()) << name << ": " << m.status().ToString();
    EXPECT_FALSE(m->Identity()) << name;
  }
  auto glee = DetectorModelFromConfig(*LoadConfig(Preset("glee_like")));
  ASSERT_TRUE(glee.ok());
  EXPECT_EQ(glee->curves.size(), 3u);
  EXPECT_EQ(glee->curve_categories, (std::vector<std::string>{"plant", "tv_monitor"}));
  EXPECT_EQ(glee->curves[1].max_recall, 0.6);
  EXPECT_EQ(glee->curves[1].area50_px, 2500);  // unset keys of a row keep the default curve's
  EXPECT_TRUE(glee->need_depth);
  EXPECT_EQ(glee->confusion.size(), 5u);
  EXPECT_EQ(glee->mask_radius_px, 2);
}

// For the 2x2 factorial the halves must add up to the whole: every perception.* key glee_like sets is set
// to the same value by exactly one of miss_only and fp_only, and neither sets anything else.
TEST(PerceptionConfig, GleeLikeIsMissOnlyPlusFpOnly) {
  auto glee = LoadConfig(Preset("glee_like"));
  auto miss = LoadConfig(Preset("miss_only"));
  auto fp = LoadConfig(Preset("fp_only"));
  ASSERT_TRUE(glee.ok() && miss.ok() && fp.ok());
  const ConfigSchema schema = DefaultSchema();
  for (const ConfigKey& key : schema.keys()) {
    if (key.path.rfind("perception.", 0) != 0 || key.path == "perception.detector") continue;
    const bool in_glee = glee->Origin(key.path) != "default";
    const bool in_miss = miss->Origin(key.path) != "default";
    const bool in_fp = fp->Origin(key.path) != "default";
    EXPECT_FALSE(in_miss && in_fp) << key.path;
    EXPECT_EQ(in_glee, in_miss || in_fp) << key.path;
    if (in_miss) {
      EXPECT_EQ(glee->ValueText(key.path), miss->ValueText(key.path)) << key.path;
    }
    if (in_fp) {
      EXPECT_EQ(glee->ValueText(key.path), fp->ValueText(key.path)) << key.path;
    }
  }
}

TEST(PerceptionConfig, NoisyKeyUnderTheGtDetectorIsAnError) {
  auto c = LoadConfigFromString("perception:\n  frame_dropout: 0.2\n", "run.yaml");
  ASSERT_FALSE(c.ok());
  const std::string m = c.status().message();
  EXPECT_NE(m.find("perception.frame_dropout (run.yaml:2)"), std::string::npos) << m;
  EXPECT_NE(m.find("perception.detector = gt"), std::string::npos) << m;
  EXPECT_TRUE(LoadConfigFromString("perception:\n  detector: noisy\n  frame_dropout: 0.2\n", "run.yaml").ok());
}

TEST(PerceptionConfig, BadRowsNameKeyAndEntry) {
  auto c = LoadConfigFromString("perception:\n  detector: noisy\n  confusion: [\"*: chair=1\", \"sofa chair=1\"]\n",
                                "run.yaml");
  ASSERT_FALSE(c.ok());
  std::string m = c.status().message();
  EXPECT_NE(m.find("perception.confusion (run.yaml:3)"), std::string::npos) << m;
  EXPECT_NE(m.find("entry 2"), std::string::npos) << m;
  c = LoadConfig("", {"perception.detector=noisy", "perception.category_recall=[\"plant: max_recall=1.5\"]"});
  ASSERT_FALSE(c.ok());
  m = c.status().message();
  EXPECT_NE(m.find("perception.category_recall (--set"), std::string::npos) << m;
  EXPECT_NE(m.find("max_recall = 1.5 is out of range: must be in [0, 1]"), std::string::npos) << m;
  c = LoadConfig("", {"perception.detector=noisy", "perception.miss_persistence=1"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("perception.miss_persistence"), std::string::npos) << c.status().message();
}

}  // namespace
}  // namespace bn
