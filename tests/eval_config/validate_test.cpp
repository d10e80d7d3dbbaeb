// Validate*Config holds a struct built in code (bindings, benchmarks, tests) to its key table: errors name the
// config key, every settings struct's defaults pass, and for every key of DefaultSchema() the table check and the
// YAML loader agree on in-range and out-of-range values.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "src/eval/config.h"
#include "src/eval/eval_setup.h"
#include "src/eval/perception_setup.h"
#include "src/llm/client.h"
#include "src/nav/agent_dynamics.h"
#include "src/nav/navmesh_settings.h"
#include "src/render/camera.h"
#include "src/sim/batch_simulator.h"
#include "src/sim/fpe_agent.h"
#include "src/sim/instructnav_policy.h"
#include "src/sim/shf_policy.h"

namespace bn {
namespace {

std::string MessageOf(const Status& s) { return s.ok() ? "(ok)" : s.message(); }

TEST(ValidateConfig, EveryStructsDefaultsPass) {
  EXPECT_EQ(MessageOf(ValidateSimConfig(SimConfig{})), "(ok)");
  EXPECT_EQ(MessageOf(ValidateCamera(CameraSpec{})), "(ok)");
  EXPECT_EQ(MessageOf(ValidateDynamicsConfig(DynamicsConfig{}, "sim")), "(ok)");
  EXPECT_EQ(MessageOf(ValidateNavMeshSettings(NavMeshSettings{}, "navmesh")), "(ok)");
  EXPECT_EQ(MessageOf(ValidateNavMeshSettings(HabitatDefaultNavMeshSettings(), "navmesh")), "(ok)");
  EXPECT_EQ(MessageOf(ValidateFpeConfig(FpeConfig{})), "(ok)");
  EXPECT_EQ(MessageOf(ValidateShfConfig(ShfConfig{})), "(ok)");
  EXPECT_EQ(MessageOf(ValidateInstructNavConfig(InstructNavConfig{})), "(ok)");
  EXPECT_EQ(MessageOf(llm::ValidateLlmClientConfig(llm::LlmClientConfig{})), "(ok)");
}

TEST(ValidateConfig, StructsBuiltInCodeNameTheKey) {
  SimConfig sim;
  sim.max_steps = 0;
  EXPECT_EQ(MessageOf(ValidateSimConfig(sim)), "sim.max_steps = 0 is out of range: must be in [1, 1000000]");
  sim = SimConfig{};
  sim.dynamics.turn_angle_deg = 270;  // the hand check allowed (0, 360); the key declares (0, 180]
  EXPECT_EQ(MessageOf(ValidateSimConfig(sim)), "sim.turn_angle_deg = 270 is out of range: must be in (0, 180]");
  sim = SimConfig{};
  sim.camera.min_depth_m = 6;
  EXPECT_EQ(MessageOf(ValidateSimConfig(sim)),
            "camera.min_depth_m (6.0, set in code) must be less than camera.max_depth_m (5.0, default)");
  sim = SimConfig{};
  sim.camera.hfov_deg = NAN;
  EXPECT_EQ(MessageOf(ValidateSimConfig(sim)), "camera.hfov_deg = nan is out of range: must be in (0, 180)");

  DynamicsConfig dynamics;
  dynamics.forward_step_m = 0;
  EXPECT_EQ(MessageOf(ValidateDynamicsConfig(dynamics, "follower")),
            "follower: sim.forward_step_m = 0 is out of range: must be in (0, 10]");

  FpeConfig fpe;
  fpe.map.pixel_stride = 0;
  EXPECT_EQ(MessageOf(ValidateFpeConfig(fpe)), "map.pixel_stride = 0 is out of range: must be in [1, 64]");
  fpe = FpeConfig{};
  fpe.map.resolution_m = 0.5;  // coarser than the grid: the table's rule
  EXPECT_NE(MessageOf(ValidateFpeConfig(fpe))
                .find("map.grid_resolution_m (0.2, default) must be >= map.resolution_m (0.5, set in code)"),
            std::string::npos)
      << MessageOf(ValidateFpeConfig(fpe));
  fpe = FpeConfig{};
  fpe.plan.grid_resolution_m = 0.3;  // one key (map.grid_resolution_m) fills both members
  EXPECT_NE(MessageOf(ValidateFpeConfig(fpe)).find("map.grid_resolution_m = 0.3 in FpePlanParams differs from 0.2"),
            std::string::npos)
      << MessageOf(ValidateFpeConfig(fpe));

  ShfConfig shf;
  shf.k = 0;
  EXPECT_EQ(MessageOf(ValidateShfConfig(shf)), "policy.k = 0 is out of range: must be in [1, 128]");
  shf = ShfConfig{};
  shf.fpe.scan_turns = -1;
  EXPECT_EQ(MessageOf(ValidateShfConfig(shf)), "policy.scan_turns = -1 is out of range: must be in [0, 1000]");
  shf = ShfConfig{};
  shf.llm.max_in_flight = 0;
  EXPECT_EQ(MessageOf(ValidateShfConfig(shf)), "llm.max_in_flight = 0 is out of range: must be in [1, 4096]");

  InstructNavConfig inav;
  inav.image_detail = "medium";
  EXPECT_EQ(MessageOf(ValidateInstructNavConfig(inav)),
            "policy.image_detail holds a value none of its names stands for: expected one of none, low, high, auto");
  inav = InstructNavConfig{};
  inav.temperature = 3;  // declared by ShfConfig: [0, 2]
  EXPECT_EQ(MessageOf(ValidateInstructNavConfig(inav)), "policy.temperature = 3 is out of range: must be in [0, 2]");
  inav = InstructNavConfig{};
  inav.jpeg_quality = 101;
  EXPECT_EQ(MessageOf(ValidateInstructNavConfig(inav)),
            "policy.jpeg_quality = 101 is out of range: must be in [1, 100]");

  llm::LlmClientConfig client;
  client.max_response_bytes = 10;
  EXPECT_EQ(MessageOf(llm::ValidateLlmClientConfig(client)),
            "llm.max_response_bytes = 10 is out of range: must be in [1024, 1099511627776]");

  NavMeshSettings navmesh;
  navmesh.agent_max_slope_deg = 90;
  EXPECT_EQ(MessageOf(ValidateNavMeshSettings(navmesh, "scene.navmesh.json")),
            "scene.navmesh.json: navmesh.agent_max_slope_deg = 90 is out of range: must be in [0, 90)");
}

TEST(ValidateConfig, ChecksNoTableExpressesStayWhereTheyAre) {
  SimConfig sim;
  sim.target_seen_fraction = 0;
  EXPECT_EQ(MessageOf(ValidateSimConfig(sim)), "sim.target_seen_fraction must be in (0, 1]");
  NavMeshSettings navmesh;
  navmesh.edge_max_len = INFINITY;
  EXPECT_NE(MessageOf(ValidateNavMeshSettings(navmesh, "n")).find("must be finite"), std::string::npos);
  InstructNavConfig inav;
  inav.intuition = true;
  inav.fpe.scan_turns = 4;
  EXPECT_NE(MessageOf(ValidateInstructNavConfig(inav)).find("policy.intuition needs policy.scan_turns = 12"),
            std::string::npos);
  llm::LlmClientConfig client;
  client.base_url = "127.0.0.1:8000/v1";
  EXPECT_NE(MessageOf(llm::ValidateLlmClientConfig(client)).find("must start with http://"), std::string::npos);
}

// ---- property: the table check and the loader agree, key by key ----

// A few values of the key's type: both ends of its range, a middle one, and (for numbers) values just outside.
std::vector<ConfigValue> Probes(const ConfigKey& key) {
  std::vector<ConfigValue> out{key.default_value};
  const ConfigRange& r = key.range;
  std::vector<double> numbers;
  if (r.min) {
    numbers.insert(numbers.end(), {*r.min, *r.min - 1});
    if (r.max)
      numbers.push_back((*r.min + *r.max) / 2);
    else
      numbers.push_back(*r.min + 1);
  }
  if (r.max) numbers.insert(numbers.end(), {*r.max, *r.max + 1});
  if (!r.min && !r.max) numbers.insert(numbers.end(), {-1e6, 0, 1e6});
  for (double x : numbers) {
    if (key.type == ConfigType::kInt) out.push_back(static_cast<int64_t>(std::floor(x)));
    if (key.type == ConfigType::kDouble) out.push_back(x);
    if (key.type == ConfigType::kDoubleList) out.push_back(std::vector<double>{x});
  }
  if (key.type == ConfigType::kString) {
    for (const std::string& name : key.allowed) out.push_back(name);
  }
  if (key.type == ConfigType::kBool) out.insert(out.end(), {true, false});
  return out;
}

// What --set takes for a value: quoted when it is an empty string.
std::string SetText(const ConfigValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return s->empty() ? "\"\"" : *s;
  return ConfigValueText(v);
}

// The noisy detector, so perception.* values take effect (with gt they must stay at their defaults).
const std::vector<std::string> kBase = {"perception.detector=noisy"};

template <class S>
void ExpectTableAgreesWithLoader(const KeyTable<S>& table, std::set<std::string>* covered, int* compared) {
  SCOPED_TRACE(table.name());
  const Result<ConfigTree> defaults = LoadConfigFromString("", "", kBase);
  ASSERT_TRUE(defaults.ok()) << defaults.status().message();
  S base;
  table.Read(*defaults, &base);
  ASSERT_EQ(table.Check(base), "");
  for (const auto& e : table.entries()) {
    if (!e.declares) continue;
    covered->insert(e.key.path);
    for (const ConfigValue& v : Probes(e.key)) {
      S s = base;
      for (const auto& same : table.entries()) {
        if (same.key.path == e.key.path) same.read(v, s);  // one key fills every member it feeds
      }
      if (e.value(s) != v) continue;  // the member cannot hold v (a float's rounding, a name of the same value)
      const std::string why = table.Check(s);
      std::vector<std::string> overrides = kBase;
      overrides.push_back(e.key.path + "=" + SetText(v));
      const Result<ConfigTree> loaded = LoadConfigFromString("", "", overrides);
      ++*compared;
      ASSERT_EQ(loaded.ok(), why.empty())
          << overrides.back() << ": loader says '" << (loaded.ok() ? "ok" : loaded.status().message())
          << "', the table '" << why << "'";
      // A value out of range reads the same after the loader's "--set <arg>: " as from the table.
      if (!CheckConfigValue(e.key, v).empty()) {
        const std::string& m = loaded.status().message();
        EXPECT_EQ(m.substr(m.size() - std::min(m.size(), why.size())), why) << m;
      }
    }
  }
}

TEST(ValidateConfig, TableCheckAndLoaderAgreeOnEveryKey) {
  std::set<std::string> covered;
  int compared = 0;
  // The tables DefaultSchema() is made of.
  ExpectTableAgreesWithLoader(EvalOptionsKeys(), &covered, &compared);
  ExpectTableAgreesWithLoader(FpeConfigKeys(), &covered, &compared);
  ExpectTableAgreesWithLoader(ShfConfigKeys(), &covered, &compared);
  ExpectTableAgreesWithLoader(llm::LlmClientConfigKeys(), &covered, &compared);
  ExpectTableAgreesWithLoader(InstructNavConfigKeys(), &covered, &compared);
  ExpectTableAgreesWithLoader(PerceptionConfigKeys(), &covered, &compared);
  const ConfigSchema schema = DefaultSchema();
  for (const ConfigKey& key : schema.keys()) EXPECT_TRUE(covered.count(key.path)) << key.path << " is not probed";
  EXPECT_GT(compared, 3 * static_cast<int>(covered.size()));
}

// Every client setting a researcher points at another server with is an llm.* key of the one table: YAML and
// --set reach the same members, with the table's names and ranges.
TEST(LlmClientKeys, YamlAndSetReachEveryClientSetting) {
  auto cfg = LoadConfigFromString(
      "llm:\n  url_query: api-version=2024-06-01\n  auth: api-key\n  server_kind: vllm\n  supports_n: false\n"
      "  connect_timeout_ms: 250\n  backoff_base_ms: 10\n  backoff_max_ms: 40\n  max_retry_after_ms: 5\n"
      "  jitter_seed: 7\n  use_max_completion_tokens: true\n  cache_endpoint_key: recorded\n",
      "llm.yaml", {"llm.max_in_flight=128", "llm.supports_n=true"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  auto c = LlmClientConfigFromConfig(*cfg);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->url_query, "api-version=2024-06-01");
  EXPECT_EQ(c->auth, llm::AuthStyle::kApiKeyHeader);
  EXPECT_EQ(c->server_kind, llm::ServerKind::kVllm);
  EXPECT_EQ(c->supports_n, llm::NSupport::kYes);  // --set wins over the file
  EXPECT_EQ(c->connect_timeout_ms, 250);
  EXPECT_EQ(c->backoff_base_ms, 10);
  EXPECT_EQ(c->backoff_max_ms, 40);
  EXPECT_EQ(c->max_retry_after_ms, 5);
  EXPECT_EQ(c->jitter_seed, 7u);
  EXPECT_TRUE(c->use_max_completion_tokens);
  EXPECT_EQ(c->cache_endpoint_key, "recorded");
  EXPECT_EQ(c->max_in_flight, 128);
}

TEST(LlmClientKeys, BadValuesNameTheKey) {
  auto message = [](const std::string& yaml) {
    auto cfg = LoadConfigFromString(yaml, "bad.yaml");
    if (!cfg.ok()) return cfg.status().message();
    return MessageOf(LlmClientConfigFromConfig(*cfg).status());
  };
  EXPECT_NE(message("llm:\n  max_inflight: 4\n").find("llm.max_inflight"), std::string::npos);
  EXPECT_NE(message("llm:\n  timeout_ms: 10s\n").find("llm.timeout_ms"), std::string::npos);
  EXPECT_NE(message("llm:\n  supports_n: maybe\n").find("llm.supports_n"), std::string::npos);
  EXPECT_NE(message("llm:\n  server_kind: tgi\n").find("llm.server_kind"), std::string::npos);
  const std::string backoff = message("llm:\n  backoff_base_ms: 100\n  backoff_max_ms: 50\n");
  EXPECT_NE(backoff.find("llm.backoff_max_ms (50"), std::string::npos) << backoff;
  EXPECT_NE(backoff.find("must be >= llm.backoff_base_ms (100"), std::string::npos) << backoff;
  // A struct built in code is held to the same rule.
  llm::LlmClientConfig client;
  client.model = "m";
  client.base_url = "http://127.0.0.1:1/v1";
  client.backoff_base_ms = 100;
  client.backoff_max_ms = 50;
  EXPECT_NE(MessageOf(llm::ValidateLlmClientConfig(client)).find("llm.backoff_max_ms"), std::string::npos);
}

}  // namespace
}  // namespace bn
