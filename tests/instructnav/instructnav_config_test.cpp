// configs/instructnav_gt.yaml and the InstructNav-GT keys: the file's values reach InstructNavConfig, the
// policy is built with RGB on, and each bad value is an error that names its key.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "src/eval/config.h"
#include "src/eval/eval_setup.h"

namespace bn {
namespace {

const std::string kConfig = std::string(BN_SOURCE_DIR) + "/configs/instructnav_gt.yaml";

Result<InstructNavConfig> Load(const std::vector<std::string>& overrides) {
  auto c = LoadConfig(kConfig, overrides);
  if (!c.ok()) return c.status();
  auto sim = SimConfigFromConfig(*c);
  if (!sim.ok()) return sim.status();
  // Building the policy checks every key (FPE's included); the InstructNav values are then read back on a
  // default FpeConfig.
  auto policy = MakePolicyFromConfig(*c, *sim, 1);
  if (!policy.ok()) return policy.status();
  return InstructNavConfigFromConfig(*c, FpeConfig{});
}

std::string ErrorOf(const std::vector<std::string>& overrides) {
  auto r = Load(overrides);
  EXPECT_FALSE(r.ok());
  return r.ok() ? "" : r.status().ToString();
}

TEST(InstructNavConfig, TheConfigFileIsTheCode) {
  auto c = LoadConfig(kConfig);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->get<std::string>("policy.name"), "instructnav_gt");
  EXPECT_FALSE(c->get<bool>("map.track_target_only"));
  auto sim = SimConfigFromConfig(*c);
  ASSERT_TRUE(sim.ok());
  EXPECT_TRUE(sim->rgb);  // the panorama needs colour
  auto r = Load({});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->intuition);
  EXPECT_TRUE(r->strip_spaces);
  EXPECT_FALSE(r->tolerant_parse);
  EXPECT_EQ(r->max_parse_attempts, 10);
  EXPECT_EQ(r->max_tokens, 1000);
  EXPECT_EQ(r->jpeg_quality, 95);
  EXPECT_EQ(r->image_detail, "");
  EXPECT_EQ(r->llm.model, "gpt-4.1");
  auto policy = MakePolicyFromConfig(*c, *sim, 2);
  ASSERT_TRUE(policy.ok()) << policy.status().ToString();
  EXPECT_EQ((*policy)->name(), "instructnav_gt");
  EXPECT_TRUE((*policy)->privileged());
}

TEST(InstructNavConfig, SwitchesReachTheConfig) {
  auto r = Load({"policy.intuition=false", "policy.strip_spaces=false", "policy.parse=tolerant",
                 "policy.max_parse_attempts=3", "policy.image_detail=low", "policy.jpeg_quality=80", "sim.seed=9"});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->intuition);
  EXPECT_FALSE(r->strip_spaces);
  EXPECT_TRUE(r->tolerant_parse);
  EXPECT_EQ(r->max_parse_attempts, 3);
  EXPECT_EQ(r->image_detail, "low");
  EXPECT_EQ(r->jpeg_quality, 80);
  EXPECT_EQ(r->sample_seed, 9u);
}

TEST(InstructNavConfig, ZeroParseAttemptsIsRejected) {
  EXPECT_NE(ErrorOf({"policy.max_parse_attempts=0"}).find("policy.max_parse_attempts"), std::string::npos);
}

TEST(InstructNavConfig, UnknownImageDetailIsRejected) {
  EXPECT_NE(ErrorOf({"policy.image_detail=ultra"}).find("policy.image_detail"), std::string::npos);
}

TEST(InstructNavConfig, JpegQualityOutOfRangeIsRejected) {
  EXPECT_NE(ErrorOf({"policy.jpeg_quality=101"}).find("policy.jpeg_quality"), std::string::npos);
}

TEST(InstructNavConfig, ZeroMaxTokensIsRejected) {
  EXPECT_NE(ErrorOf({"policy.max_tokens=0"}).find("policy.max_tokens"), std::string::npos);
}

TEST(InstructNavConfig, IntuitionNeedsTheTwelveViewScan) {
  const std::string e = ErrorOf({"policy.scan_turns=6"});
  EXPECT_NE(e.find("policy.intuition"), std::string::npos) << e;
  EXPECT_NE(e.find("instructnav_gt.yaml"), std::string::npos) << e;
  EXPECT_TRUE(Load({"policy.scan_turns=6", "policy.intuition=false"}).ok());
}

TEST(InstructNavConfig, BadLlmKeyIsNamed) {
  EXPECT_NE(ErrorOf({"llm.cache_mode=read-write"}).find("llm.cache_path"), std::string::npos);
}

}  // namespace
}  // namespace bn
