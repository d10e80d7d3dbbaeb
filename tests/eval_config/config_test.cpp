#include "src/eval/config.h"
#include "src/eval/eval_setup.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "src/eval/eval_setup.h"
#include "tests/common/error_cases.h"
#include "tests/common/text_file.h"

namespace bn {
namespace {

namespace fs = std::filesystem;

// A fresh scratch folder per test.
std::string Dir(const std::string& name) {
  const fs::path dir = fs::path(BN_TEST_TMP) / "eval_config" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

using testing::WriteTextFile;

// The error message of a load that must fail.
std::string ErrorOf(const Result<ConfigTree>& r) {
  EXPECT_FALSE(r.ok());
  return r.ok() ? "" : r.status().message();
}

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(Config, DefaultsWithoutAFile) {
  auto cfg = LoadConfig("");
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<int>("sim.max_steps"), 500);
  EXPECT_EQ(cfg->get<double>("sim.forward_step_m"), 0.25);
  EXPECT_EQ(cfg->get<double>("sim.turn_angle_deg"), 30.0);
  EXPECT_EQ(cfg->get<double>("sim.success_distance_m"), 0.25);
  EXPECT_EQ(cfg->get<int64_t>("camera.width"), 640);
  EXPECT_EQ(cfg->get<int>("camera.height"), 480);
  EXPECT_EQ(cfg->get<double>("camera.hfov_deg"), 79.0);
  EXPECT_EQ(cfg->get<float>("camera.height_m"), 0.88f);
  EXPECT_EQ(cfg->get<double>("navmesh.agent_radius_m"), 0.18);
  EXPECT_EQ(cfg->get<std::string>("dataset.split"), "val");
  EXPECT_EQ(cfg->get<std::string>("policy.name"), "fpe");
  EXPECT_EQ(cfg->get<int>("eval.batch"), 32);
  EXPECT_EQ(cfg->get<int>("eval.threads"), 0);
  EXPECT_EQ(cfg->Origin("sim.max_steps"), "default");
  EXPECT_EQ(cfg->name(), "default");
  EXPECT_TRUE(cfg->files().empty());
}

TEST(Config, NestedAndDottedKeysNameTheSameKey) {
  const std::string path = WriteTextFile(Dir("nested"), "run.yaml",
                                         "sim:\n"
                                         "  max_steps: 200\n"
                                         "  seed: 7\n"
                                         "camera.width: 320\n"
                                         "policy:\n"
                                         "  name: shf\n");
  auto cfg = LoadConfig(path);
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<int>("sim.max_steps"), 200);
  EXPECT_EQ(cfg->get<int64_t>("sim.seed"), 7);
  EXPECT_EQ(cfg->get<int>("camera.width"), 320);
  EXPECT_EQ(cfg->get<std::string>("policy.name"), "shf");
  EXPECT_EQ(cfg->Origin("sim.max_steps"), path + ":2");
  EXPECT_EQ(cfg->Origin("camera.width"), path + ":4");
  EXPECT_EQ(cfg->name(), "run");
  EXPECT_EQ(cfg->files(), std::vector<std::string>{path});
}

TEST(Config, IntegerKeyReadsAsDoubleAndDoubleKeyTakesAnInteger) {
  auto cfg = LoadConfigFromString("sim:\n  turn_angle_deg: 15\n", "t.yaml");
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<double>("sim.turn_angle_deg"), 15.0);
  EXPECT_EQ(cfg->get<double>("sim.max_steps"), 500.0);
}

TEST(Config, UnknownKeyNamesKeyFileAndLine) {
  const std::string path = WriteTextFile(Dir("unknown"), "bad.yaml", "sim:\n  max_steps: 10\n  max_stpes: 20\n");
  const std::string m = ErrorOf(LoadConfig(path));
  EXPECT_TRUE(Contains(m, path + ":3")) << m;
  EXPECT_TRUE(Contains(m, "unknown key 'sim.max_stpes'")) << m;
  EXPECT_TRUE(Contains(m, "did you mean 'sim.max_steps'")) << m;
}

// A config that must not load, and what the error names: config text under a file name (Text), or one --set
// override with no config file (Set).
struct BadLoad {
  std::string name;
  std::string file, yaml;  // Text
  std::string set;         // Set
  std::string message_has;
};

BadLoad Text(const std::string& name, const std::string& file, const std::string& yaml, const std::string& what) {
  return BadLoad{name, file, yaml, "", what};
}

BadLoad Set(const std::string& name, const std::string& set, const std::string& what) {
  return BadLoad{name, "", "", set, what};
}

void PrintTo(const BadLoad& c, std::ostream* os) { *os << c.name; }

class ConfigBad : public ::testing::TestWithParam<BadLoad> {};

TEST_P(ConfigBad, IsRejected) {
  const BadLoad& c = GetParam();
  testing::ExpectErrorHas(c.set.empty() ? LoadConfigFromString(c.yaml, c.file) : LoadConfig("", {c.set}),
                          {c.message_has});
}

const BadLoad kBadTexts[] = {
    Text("UnknownTopLevelSection", "x.yaml", "simulator:\n  max_steps: 3\n", "x.yaml:1: unknown key 'simulator'"),
    Text("OutOfRangeInteger", "r.yaml", "sim:\n  max_steps: 0\n",
         "r.yaml:2: sim.max_steps = 0 is out of range: must be in [1, 1000000]"),
    Text("OutOfRangeOpenBound", "r.yaml", "sim.forward_step_m: 0.0\n",
         "sim.forward_step_m = 0 is out of range: must be in (0, 10]"),
    Text("RightLeafInTheWrongSectionIsSuggested", "x.yaml", "eval:\n  max_steps: 3\n", "did you mean 'sim.max_steps'"),
    Text("SectionGivenAValue", "s.yaml", "sim: 3\n", "s.yaml:1: 'sim' is a section"),
    Text("KeyWithoutValue", "e.yaml", "dataset:\n  split:\n", "e.yaml:2: dataset.split has no value"),
    Text("KeySetTwiceInOneFile", "twice.yaml", "sim:\n  max_steps: 10\nsim.max_steps: 20\n",
         "twice.yaml:3: sim.max_steps is already set in this file at twice.yaml:2"),
    Text("CrossKeyCheckNamesBothKeysAndOrigins", "c.yaml", "camera:\n  min_depth_m: 6.0\n",
         "camera.min_depth_m (6.0, c.yaml:2) must be less than camera.max_depth_m (5.0, default)"),
    Text("WrongTypeString", "w.yaml", "sim:\n  max_steps: lots\n",
         "w.yaml:2: sim.max_steps = 'lots' has the wrong type: expected an integer"),
    Text("NonFiniteNumberIsRejected", "n.yaml", "sim.turn_angle_deg: .inf\n", "has the wrong type"),
    Text("WrongTypeFractionForAnInteger", "w.yaml", "camera:\n  width: 320.5\n",
         "camera.width = '320.5' has the wrong type"),
    Text("TopLevelNotAMap", "l.yaml", "- a\n- b\n", "l.yaml: the top level must be a map"),
    Text("WrongTypeListForANumber", "w.yaml", "camera:\n  hfov_deg: [1, 2]\n",
         "camera.hfov_deg = a list has the wrong type: expected a number"),
    Text("EnumValueNotAllowed", "p.yaml", "policy:\n  name: fpx\n",
         "policy.name = 'fpx' is not allowed: expected one of fpe, shf, lfg, instructnav_gt, oracle, random"),
};

INSTANTIATE_TEST_SUITE_P(Config, ConfigBad, ::testing::ValuesIn(kBadTexts), testing::CaseName<BadLoad>);

TEST(Config, WrongTypeBoolean) {
  ConfigSchema schema = DefaultSchema();
  schema.Bool("render.rgb", false, "render RGB too");
  auto ok = LoadConfigFromString("render.rgb: true\n", "b.yaml", {}, schema);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_TRUE(ok->get<bool>("render.rgb"));
  const std::string m = ErrorOf(LoadConfigFromString("render.rgb: yes\n", "b.yaml", {}, schema));
  EXPECT_TRUE(Contains(m, "render.rgb = 'yes' has the wrong type: expected a boolean")) << m;
}

// Found by fuzz_config_yaml: the byte 0x92 in a string reached the JSON writer of the resolved config, which threw.
TEST(Config, NonUtf8StringIsRejectedNamingTheKey) {
  std::string m = ErrorOf(LoadConfigFromString("llm:\n  cache_path: x.sq\x92\xda.db\n", "u.yaml"));
  EXPECT_TRUE(Contains(m, "u.yaml:2: llm.cache_path is not valid UTF-8 text (byte 0x92 at offset 4)")) << m;
  m = ErrorOf(LoadConfigFromString("scene:\n  remove: [ok, bad\x92]\n", "l.yaml"));
  EXPECT_TRUE(Contains(m, "scene.remove is not valid UTF-8 text")) << m;
  m = ErrorOf(LoadConfigFromString("", "o.yaml", {"llm.cache_path=a\xc3"}));
  EXPECT_TRUE(Contains(m, "--set llm.cache_path=a\xc3: llm.cache_path is not valid UTF-8 text (byte 0xc3 at offset 1)"))
      << m;
  // Multi-byte text is fine, and the resolved config still writes as JSON.
  auto ok = LoadConfigFromString("llm:\n  cache_path: caf\xc3\xa9-\xe2\x82\xac.db\n", "v.yaml");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_TRUE(Contains(ok->ToJson(-1), "caf\xc3\xa9-\xe2\x82\xac.db"));
}

TEST(Config, YamlThatDoesNotParse) {
  auto r = LoadConfigFromString("sim:\n  max_steps: [1, 2\n", "y.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kParseError);
  EXPECT_TRUE(Contains(r.status().message(), "y.yaml:")) << r.status().message();
  EXPECT_TRUE(Contains(r.status().message(), "YAML does not parse")) << r.status().message();
}

TEST(Config, MissingFileIsNotFound) {
  auto r = LoadConfig("/nonexistent/dir/cfg.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(Contains(r.status().message(), "/nonexistent/dir/cfg.yaml")) << r.status().message();
}

TEST(Config, EmptyFileGivesDefaults) {
  const std::string path = WriteTextFile(Dir("empty"), "empty.yaml", "# nothing yet\n");
  auto cfg = LoadConfig(path);
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<int>("sim.max_steps"), 500);
  EXPECT_EQ(cfg->name(), "empty");
}

// ---- overrides ----

TEST(ConfigOverride, NestedKeyOverridesTheFile) {
  const std::string path = WriteTextFile(Dir("override"), "o.yaml", "sim:\n  max_steps: 200\n");
  auto cfg = LoadConfig(path, {"sim.max_steps=100", "camera.hfov_deg=90", "sim.max_steps=150"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<int>("sim.max_steps"), 150);  // the last --set wins
  EXPECT_EQ(cfg->Origin("sim.max_steps"), "--set sim.max_steps=150");
  EXPECT_EQ(cfg->get<double>("camera.hfov_deg"), 90.0);
}

const BadLoad kBadOverrides[] = {
    Set("UnknownKeyNamesTheArgument", "sim.max_step=3",
        "--set sim.max_step=3: unknown key 'sim.max_step' (did you mean 'sim.max_steps'?)"),
    Set("OutOfRangeNamesTheArgument", "eval.batch=0", "--set eval.batch=0: eval.batch = 0 is out of range"),
    Set("WrongTypeNamesTheArgument", "eval.threads=four",
        "--set eval.threads=four: eval.threads = 'four' has the wrong type"),
    Set("MissingEqualsSign", "sim.max_steps", "--set sim.max_steps: expected key=value"),
    Set("SectionCannotBeSet", "sim=3", "--set sim=3: 'sim' is a section"),
    Set("BaseCannotBeSet", "base=x.yaml", "includes cannot be set from the command line"),
};

INSTANTIATE_TEST_SUITE_P(ConfigOverride, ConfigBad, ::testing::ValuesIn(kBadOverrides), testing::CaseName<BadLoad>);

TEST(ConfigOverride, StringsAreVerbatimUnlessQuoted) {
  auto cfg = LoadConfig("", {"dataset.episodes={split}/{split}.json.gz", "dataset.scenes_dir=", "dataset.path='a: b'"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<std::string>("dataset.episodes"), "{split}/{split}.json.gz");
  EXPECT_EQ(cfg->get<std::string>("dataset.scenes_dir"), "");
  EXPECT_EQ(cfg->get<std::string>("dataset.path"), "a: b");
}

TEST(ConfigOverride, ListsUseYamlFlowSyntax) {
  ConfigSchema schema = DefaultSchema();
  schema.StringList("dataset.scenes", {}, "only these scenes");
  schema.DoubleList("policy.weights", {1.0}, ConfigRange::Closed(0, 1), "mix weights");
  auto cfg = LoadConfigFromString("dataset.scenes: [a, b]\n", "l.yaml", {"policy.weights=[0.25, 0.75]"}, schema);
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<std::vector<std::string>>("dataset.scenes"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(cfg->get<std::vector<double>>("policy.weights"), (std::vector<double>{0.25, 0.75}));
  const std::string m = ErrorOf(LoadConfigFromString("", "", {"policy.weights=[0.5, 2]"}, schema));
  EXPECT_TRUE(Contains(m, "policy.weights has an element 2 out of range")) << m;
}

// ---- includes ----

TEST(ConfigInclude, ChainAppliesBasesFirst) {
  const std::string dir = Dir("chain");
  WriteTextFile(dir, "common/base.yaml", "sim:\n  max_steps: 100\n  seed: 1\ncamera.width: 100\n");
  WriteTextFile(dir, "fpe.yaml", "base: common/base.yaml\nsim.seed: 2\npolicy.name: fpe\ncamera.width: 200\n");
  const std::string shf = WriteTextFile(dir, "shf.yaml", "base: fpe.yaml\npolicy:\n  name: shf\ncamera.width: 300\n");
  auto cfg = LoadConfig(shf, {"camera.width=400"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<int>("sim.max_steps"), 100);  // only the deepest base sets it
  EXPECT_EQ(cfg->get<int>("sim.seed"), 2);         // fpe.yaml beats its base
  EXPECT_EQ(cfg->get<std::string>("policy.name"), "shf");
  EXPECT_EQ(cfg->get<int>("camera.width"), 400);  // --set beats every file
  EXPECT_EQ(cfg->Origin("sim.seed"), dir + "/fpe.yaml:2");
  EXPECT_EQ(cfg->Origin("sim.max_steps"), dir + "/common/base.yaml:2");
  ASSERT_EQ(cfg->files().size(), 3u);
  EXPECT_EQ(cfg->files()[0], dir + "/common/base.yaml");
  EXPECT_EQ(cfg->files()[1], dir + "/fpe.yaml");
  EXPECT_EQ(cfg->files()[2], shf);
  EXPECT_EQ(cfg->name(), "shf");
}

TEST(ConfigInclude, BaseIsRelativeToTheIncludingFile) {
  const std::string dir = Dir("relative");
  WriteTextFile(dir, "sub/shared.yaml", "sim.max_steps: 42\n");
  WriteTextFile(dir, "sub/mid.yaml", "base: shared.yaml\n");  // sub/shared.yaml, not <dir>/shared.yaml
  const std::string top = WriteTextFile(dir, "top.yaml", "base: sub/mid.yaml\n");
  auto cfg = LoadConfig(top);
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<int>("sim.max_steps"), 42);
}

TEST(ConfigInclude, ListOfBasesLaterWins) {
  const std::string dir = Dir("list");
  WriteTextFile(dir, "a.yaml", "sim.max_steps: 1\nsim.seed: 5\n");
  WriteTextFile(dir, "b.yaml", "sim.max_steps: 2\n");
  auto cfg = LoadConfig(WriteTextFile(dir, "top.yaml", "base: [a.yaml, b.yaml]\n"));
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<int>("sim.max_steps"), 2);
  EXPECT_EQ(cfg->get<int>("sim.seed"), 5);
}

TEST(ConfigInclude, CycleIsAnError) {
  const std::string dir = Dir("cycle");
  WriteTextFile(dir, "a.yaml", "base: b.yaml\n");
  WriteTextFile(dir, "b.yaml", "base: a.yaml\n");
  const std::string m = ErrorOf(LoadConfig(dir + "/a.yaml"));
  EXPECT_TRUE(Contains(m, "include cycle: " + dir + "/a.yaml -> " + dir + "/b.yaml -> " + dir + "/a.yaml")) << m;
}

TEST(ConfigInclude, MissingBaseNamesTheIncludingLine) {
  const std::string dir = Dir("missing_base");
  const std::string top = WriteTextFile(dir, "top.yaml", "sim.seed: 1\nbase: nope.yaml\n");
  auto r = LoadConfig(top);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(Contains(r.status().message(), top + ":2: config file " + dir + "/nope.yaml not found"))
      << r.status().message();
}

TEST(ConfigInclude, ErrorsInsideABaseNameTheBaseFile) {
  const std::string dir = Dir("bad_base");
  WriteTextFile(dir, "base.yaml", "sim:\n  max_steps: -5\n");
  const std::string m = ErrorOf(LoadConfig(WriteTextFile(dir, "top.yaml", "base: base.yaml\n")));
  EXPECT_TRUE(Contains(m, dir + "/base.yaml:2: sim.max_steps = -5 is out of range")) << m;
}

const BadLoad kBadIncludes[] = {
    Text("DefaultsKeyGetsAHint", "d.yaml", "defaults: [fpe.yaml]\n",
         "unknown key 'defaults' (an include is written 'base: other.yaml')"),
};

INSTANTIATE_TEST_SUITE_P(ConfigInclude, ConfigBad, ::testing::ValuesIn(kBadIncludes), testing::CaseName<BadLoad>);

// ---- cross-key rules, output, schema ----

TEST(Config, ToJsonIsNestedInSchemaOrder) {
  auto cfg = LoadConfig("", {"sim.max_steps=321", "policy.name=lfg"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  const auto j = nlohmann::ordered_json::parse(cfg->ToJson());
  EXPECT_EQ(j["sim"]["max_steps"], 321);
  EXPECT_EQ(j["sim"]["forward_step_m"], 0.25);
  EXPECT_EQ(j["policy"]["name"], "lfg");
  EXPECT_EQ(j["dataset"]["path"], "data/proc-val");
  // The core sections come first, in schema order; modules (map, llm, ...) add theirs after.
  std::vector<std::string> sections;
  for (const auto& [k, v] : j.items()) sections.push_back(k);
  ASSERT_GE(sections.size(), 7u);
  EXPECT_EQ(std::vector<std::string>(sections.begin(), sections.begin() + 7),
            (std::vector<std::string>{"dataset", "sim", "camera", "navmesh", "scene", "policy", "eval"}));
  EXPECT_EQ(cfg->ToJson(-1).find('\n'), std::string::npos);
}

TEST(ConfigSchemaTest, ModulesRegisterTheirOwnKeys) {
  ConfigSchema schema = DefaultSchema();
  schema.Double("policy.test_only_radius_m", 0.2, ConfigRange::Positive(), "a key only this test declares");
  auto cfg = LoadConfigFromString("policy:\n  name: fpe\n  test_only_radius_m: 0.4\n", "fpe.yaml", {}, schema);
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<double>("policy.test_only_radius_m"), 0.4);
  // Without the registration the same file is rejected.
  const std::string m = ErrorOf(LoadConfigFromString("policy:\n  test_only_radius_m: 0.4\n", "fpe.yaml"));
  EXPECT_TRUE(Contains(m, "unknown key 'policy.test_only_radius_m'")) << m;
}

TEST(ConfigSchemaTest, BadDeclarationsFailTheLoad) {
  {
    ConfigSchema s = DefaultSchema();
    s.Int("sim.max_steps", 3, ConfigRange::Any(), "again");
    EXPECT_TRUE(Contains(s.status().message(), "'sim.max_steps' is declared twice"));
    auto r = LoadConfig("", {}, s);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kInternal);
  }
  {
    ConfigSchema s;
    s.Int("a.b", 0, ConfigRange::Closed(1, 2), "");
    EXPECT_TRUE(Contains(s.status().message(), "the default = 0 is out of range")) << s.status().message();
  }
  {
    ConfigSchema s;
    s.Int("a.b", 1, ConfigRange::Any(), "").Int("a", 1, ConfigRange::Any(), "");
    EXPECT_TRUE(Contains(s.status().message(), "'a' is also a section")) << s.status().message();
  }
  {
    ConfigSchema s;
    s.Int("a", 1, ConfigRange::Any(), "").Int("a.b", 1, ConfigRange::Any(), "");
    EXPECT_TRUE(Contains(s.status().message(), "lies inside key 'a'")) << s.status().message();
  }
  {
    ConfigSchema s;
    s.Enum("a.mode", "x", {"y", "z"}, "");
    EXPECT_TRUE(Contains(s.status().message(), "is not allowed")) << s.status().message();
  }
  {
    ConfigSchema s;
    s.Add({"Bad.Key", ConfigType::kInt, int64_t{1}, "", {}, {}, {}});
    EXPECT_TRUE(Contains(s.status().message(), "not a valid path")) << s.status().message();
  }
  {
    ConfigSchema s;
    s.Add({"a.b", ConfigType::kDouble, std::string("x"), "", {}, {}, {}});
    EXPECT_TRUE(Contains(s.status().message(), "the default is not a number")) << s.status().message();
  }
}

TEST(ConfigSchemaTest, MarkdownTableListsEveryKey) {
  const ConfigSchema s = DefaultSchema();
  const std::string table = s.MarkdownTable();
  for (const auto& k : s.keys()) EXPECT_TRUE(Contains(table, "| `" + k.path + "` |")) << k.path;
  EXPECT_TRUE(Contains(table, "| `sim.max_steps` | int | `500` | [1, 1000000] |")) << table;
}

TEST(ConfigDeathTest, GetWithAnUndeclaredKeyAborts) {
  auto cfg = LoadConfig("");
  ASSERT_TRUE(cfg.ok());
  EXPECT_DEATH(cfg->get<int>("sim.nope"), "not declared");
  EXPECT_DEATH(cfg->get<int>("policy.name"), "another type");
}

TEST(ConfigPresets, HabitatBenchmarkValuesBelowTheFileAndOverrides) {
  auto preset = LoadConfig("", {"dataset.preset=hm3d_v2"});
  ASSERT_TRUE(preset.ok()) << preset.status().ToString();
  EXPECT_DOUBLE_EQ(preset->get<double>("sim.success_distance_m"), 0.1);
  EXPECT_EQ(preset->get<int>("sim.max_steps"), 500);
  EXPECT_DOUBLE_EQ(preset->get<double>("camera.hfov_deg"), 79);
  EXPECT_DOUBLE_EQ(preset->get<double>("navmesh.agent_radius_m"), 0.18);
  EXPECT_TRUE(Contains(preset->Origin("sim.success_distance_m"), "configs/datasets/hm3d_v2.yaml:"));
  EXPECT_TRUE(Contains(preset->Origin("sim.success_distance_m"), "(dataset.preset)"));
  // The config file and --set still win over the preset.
  auto mine =
      LoadConfigFromString("dataset.preset: mp3d\nsim.success_distance_m: 0.3\n", "p.yaml", {"camera.width=320"});
  ASSERT_TRUE(mine.ok()) << mine.status().ToString();
  EXPECT_DOUBLE_EQ(mine->get<double>("sim.success_distance_m"), 0.3);
  EXPECT_EQ(mine->get<int>("camera.width"), 320);
  EXPECT_EQ(mine->get<int>("camera.height"), 480);
  // The same file as an include.
  auto included =
      LoadConfigFromString("base: " + std::string(BN_SOURCE_DIR) + "/configs/datasets/hm3d_v1.yaml\n", "i.yaml");
  ASSERT_TRUE(included.ok()) << included.status().ToString();
  EXPECT_DOUBLE_EQ(included->get<double>("sim.success_distance_m"), 0.1);
  const std::string bad = ErrorOf(LoadConfig("", {"dataset.preset=hm3d_v3"}));
  EXPECT_TRUE(Contains(bad, "hm3d_v1, hm3d_v2, mp3d")) << bad;
}

TEST(ConfigSceneKeys, UpScaleAndEditsReachTheSceneSetup) {
  auto cfg = LoadConfig("", {"scene.up=y", "scene.scale=0.01", "scene.remove=[^Door, lamp]",
                             "navmesh.non_walkable=[terrain]", "dataset.cache_dir=/tmp/somewhere"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->get<std::string>("scene.up"), "y");
  EXPECT_EQ(cfg->get<std::vector<std::string>>("scene.remove"), (std::vector<std::string>{"^Door", "lamp"}));
  auto options = EvalOptionsFromConfig(*cfg);
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  EXPECT_EQ(options->scenes.load.up_axis, UpAxis::kY);
  EXPECT_FLOAT_EQ(options->scenes.load.scale, 0.01f);
  EXPECT_EQ(options->scenes.load.non_walkable, std::vector<std::string>{"terrain"});
  EXPECT_EQ(options->scenes.cache_dir, "/tmp/somewhere");
  EXPECT_EQ(options->scenes.explicit_keys,
            (std::vector<std::string>{"scene.up", "scene.scale", "scene.remove", "navmesh.non_walkable"}));
  EXPECT_TRUE(Contains(ErrorOf(LoadConfig("", {"scene.up=x"})), "auto, y, z"));
  EXPECT_TRUE(Contains(ErrorOf(LoadConfig("", {"scene.scale=-1"})), "scene.scale"));
}

TEST(ConfigDatasetPaths, OwnLayoutAndHabitatInstall) {
  auto own = LoadConfig("", {"dataset.path=/data/proc-val", "dataset.split=val"});
  ASSERT_TRUE(own.ok());
  DatasetPaths p = ResolveDatasetPaths(*own);
  EXPECT_EQ(p.split_file, "/data/proc-val/episodes/val/val.json.gz");
  EXPECT_EQ(p.scenes_dir, "/data/proc-val/scenes");

  auto habitat = LoadConfig("", {"dataset.episodes=data/datasets/objectnav/hm3d/v1/{split}/{split}.json.gz",
                                 "dataset.split=val_mini", "dataset.scenes_dir=data/scene_datasets"});
  ASSERT_TRUE(habitat.ok());
  p = ResolveDatasetPaths(*habitat);
  EXPECT_EQ(p.split_file, "data/datasets/objectnav/hm3d/v1/val_mini/val_mini.json.gz");
  EXPECT_EQ(p.scenes_dir, "data/scene_datasets");

  auto both_empty = LoadConfig("", {"dataset.path="});
  EXPECT_TRUE(Contains(ErrorOf(both_empty), "dataset.path and dataset.episodes are both empty"));
}

TEST(ConfigDatasetPaths, RealSplitFileFromAConfigLoads) {
  // The real habitat-challenge files, addressed the way a habitat install is.
  const std::string root = std::string(BN_SHARED_DIR) + "/data/third_party/habitat-challenge";
  auto cfg = LoadConfig(
      "", {"dataset.episodes=" + root + "/objectnav_hm3d_v2_val_mini/{split}.json.gz", "dataset.split=val_mini"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_TRUE(fs::exists(ResolveDatasetPaths(*cfg).split_file)) << ResolveDatasetPaths(*cfg).split_file;
}

// ---- key tables ----

struct TableA {
  int n = 1;
  double x = 0.5;
};
struct TableB {
  TableA a;
  double y = 2.0;
  int copy_of_n = 0;
};

KeyTable<TableA> TableAKeys(int* rule_runs) {
  return KeyTable<TableA>("TableA")
      .Number("ta.n", &TableA::n, ConfigRange::Closed(0, 10), "n")
      .Number("ta.x", &TableA::x, ConfigRange::Any(), "x")
      .Require([rule_runs](const ConfigValues&) {
        ++*rule_runs;
        return std::string();
      });
}

TEST(ConfigSchemaTest, ATableIncludedTwiceIsOneDeclaration) {
  int runs = 0;
  const KeyTable<TableA> a = TableAKeys(&runs);
  const auto b = KeyTable<TableB>("TableB")
                     .Include(&TableB::a, a)
                     .Number("tb.y", &TableB::y, ConfigRange::Any(), "y")
                     .Also("ta.n", &TableB::copy_of_n);
  ConfigSchema s;
  s.Add(a).Add(b);
  ASSERT_TRUE(s.status().ok()) << s.status().ToString();
  EXPECT_EQ(s.keys().size(), 3u);
  auto cfg = LoadConfigFromString("ta.n: 4\ntb.y: 3.5\n", "t.yaml", {}, s);
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(runs, 1);  // the rule of TableA runs once
  TableB out;
  b.Read(*cfg, &out);
  EXPECT_EQ(out.a.n, 4);
  EXPECT_EQ(out.a.x, 0.5);
  EXPECT_EQ(out.y, 3.5);
  EXPECT_EQ(out.copy_of_n, 4);
}

TEST(ConfigSchemaTest, TwoTablesDeclaringOneKeyIsAnError) {
  struct Other {
    int n = 2;
  };
  int runs = 0;
  ConfigSchema s;
  s.Add(TableAKeys(&runs)).Add(KeyTable<Other>("Other").Number("ta.n", &Other::n, ConfigRange::Closed(0, 5), ""));
  const std::string m = s.status().message();
  EXPECT_TRUE(Contains(m, "'ta.n' is declared by TableA and by Other")) << m;
  EXPECT_FALSE(LoadConfig("", {}, s).ok());
}

TEST(ConfigSchemaTest, AlsoNeedsAKeyOfTheSameType) {
  struct Reader {
    int n = 0;
    std::string text;
  };
  {
    ConfigSchema s;
    s.Add(KeyTable<Reader>("Reader").Also("nowhere.n", &Reader::n));
    EXPECT_TRUE(Contains(s.status().message(), "Reader reads key 'nowhere.n', which no table declares"))
        << s.status().message();
  }
  {
    int runs = 0;
    ConfigSchema s;
    s.Add(TableAKeys(&runs)).Add(KeyTable<Reader>("Reader").Also("ta.n", &Reader::text));
    EXPECT_TRUE(Contains(s.status().message(), "Reader reads key 'ta.n' as a string")) << s.status().message();
  }
  {
    struct Flags {
      bool tolerant = false;
    };
    ConfigSchema s = DefaultSchema();
    s.Add(KeyTable<Flags>("Flags").Also("policy.parse", &Flags::tolerant, {{"strict", false}, {"loose", true}}));
    EXPECT_TRUE(Contains(s.status().message(), "with other names")) << s.status().message();
  }
}

// A value of `key` other than its default that the full schema accepts ("" when the test knows none).
std::vector<std::string> OtherValues(const ConfigKey& key) {
  switch (key.type) {
    case ConfigType::kBool: return {std::get<bool>(key.default_value) ? "false" : "true"};
    case ConfigType::kInt: {
      const int64_t d = std::get<int64_t>(key.default_value);
      return {std::to_string(d + 1), std::to_string(d - 1)};
    }
    case ConfigType::kDouble: return {"0.5", "0.25", "0.75", "0.1", "1.5", "2", "3", "0.125", "10", "100", "10000"};
    case ConfigType::kString: {
      if (key.allowed.empty()) return {"other_text"};
      std::vector<std::string> names;
      for (const auto& name : key.allowed) {
        if (ConfigValue(name) != key.default_value) names.push_back(name);
      }
      return names;
    }
    case ConfigType::kStringList: return {"[a, b]"};
    case ConfigType::kDoubleList: return {"[0.5, 0.25]"};
  }
  return {};
}

// Every entry of `table` reads its key into the struct: a non-default value set with --set comes back out of
// the member (so no key is left unread or read into the wrong member).
template <class S>
void ExpectEveryKeyReachesItsMember(const KeyTable<S>& table) {
  const ConfigSchema schema = DefaultSchema();
  for (const auto& e : table.entries()) {
    const ConfigKey* key = schema.Find(e.key.path);
    ASSERT_NE(key, nullptr) << table.name() << ": " << e.key.path;
    bool tried = false;
    for (const std::string& text : OtherValues(*key)) {
      if (ConfigValue(text) == key->default_value) continue;
      auto cfg = LoadConfig("", {e.key.path + "=" + text});
      if (!cfg.ok()) continue;  // out of range or against a cross-key rule: try the next value
      if (*cfg->Find(e.key.path) == key->default_value) continue;
      tried = true;
      S s{};
      table.Read(*cfg, &s);
      EXPECT_EQ(e.value(s), *cfg->Find(e.key.path)) << table.name() << ": " << e.key.path << " = " << text;
      EXPECT_NE(e.value(s), e.value(S{})) << table.name() << ": " << e.key.path << " = " << text;
      break;
    }
    EXPECT_TRUE(tried) << table.name() << ": no other value of " << e.key.path << " loads";
  }
}

TEST(ConfigSchemaTest, EveryKeyReachesItsMember) {
  ExpectEveryKeyReachesItsMember(EvalOptionsKeys());
  ExpectEveryKeyReachesItsMember(FpeConfigKeys());
  ExpectEveryKeyReachesItsMember(ShfConfigKeys());
  ExpectEveryKeyReachesItsMember(llm::LlmClientConfigKeys());
  ExpectEveryKeyReachesItsMember(InstructNavConfigKeys());
}

TEST(ConfigSchemaTest, EverySchemaKeyBelongsToATable) {
  const ConfigSchema s = DefaultSchema();
  ASSERT_TRUE(s.status().ok()) << s.status().ToString();
  for (const auto& k : s.keys()) EXPECT_FALSE(k.owner.empty()) << k.path;
}

// The key reference in src/data/README.md is `batchnav config keys --markdown`. BN_REGENERATE_GOLDEN=1 rewrites
// it (between the two marker lines) instead of comparing.
TEST(ConfigDocs, TheReadmeKeyTableIsTheSchemas) {
  const std::string path = std::string(BN_SOURCE_DIR) + "/src/data/README.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const std::string begin = "<!-- config keys: generated by `batchnav config keys --markdown`; do not edit -->\n";
  const std::string end = "<!-- end of config keys -->";
  const size_t a = text.find(begin), b = text.find(end);
  ASSERT_NE(a, std::string::npos) << path << " has no line " << begin;
  ASSERT_NE(b, std::string::npos) << path << " has no line " << end;
  ASSERT_LT(a, b);
  const std::string table = DefaultSchema().MarkdownTable();
  const char* regenerate = std::getenv("BN_REGENERATE_GOLDEN");
  if (regenerate && std::string(regenerate) == "1") {
    std::ofstream(path) << text.substr(0, a + begin.size()) + table + text.substr(b);
    GTEST_SKIP() << "rewrote the key table in " << path;
  }
  EXPECT_EQ(text.substr(a + begin.size(), b - a - begin.size()), table)
      << path << " is out of date: BN_REGENERATE_GOLDEN=1 build/bin/eval_config_tests --gtest_filter=ConfigDocs.*";
}

TEST(ConfigDocs, TextTableHasEveryKeyOnItsLine) {
  const ConfigSchema s = DefaultSchema();
  std::istringstream lines(s.TextTable());
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("key ", 0), 0u) << line;
  for (const auto& k : s.keys()) {
    ASSERT_TRUE(std::getline(lines, line));
    EXPECT_EQ(line.rfind(k.path + " ", 0), 0u) << line;
  }
}

}  // namespace
}  // namespace bn
