// Experiment configs: the input is a config file's YAML (its includes resolve in a scratch folder holding a
// valid base.yaml, one that includes itself and one that is not YAML); after a NUL byte, one --set override per
// line. A loaded config is dumped and hashed as the run manifest does.
#include <cstdint>
#include <fstream>

#include "src/eval/config.h"
#include "src/eval/run_manifest.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

const std::string& ConfigDir() {
  static const std::string dir = [] {
    const std::string d = bn::fuzz::ScratchDir();
    std::ofstream(d + "/base.yaml") << "sim:\n  max_steps: 50\ncamera.width: 64\npolicy:\n  name: oracle\n";
    std::ofstream(d + "/loop.yaml") << "base: loop.yaml\n";
    std::ofstream(d + "/broken.yaml") << "sim: [1, 2\n";
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bn::ConfigSchema schema = bn::DefaultSchema();
  const bn::fuzz::SplitInput in = bn::fuzz::SplitAtNul(bn::fuzz::Bytes(data, size));
  auto config = bn::LoadConfigFromString(std::string(in.head), ConfigDir() + "/main.yaml", in.lines, schema);
  if (!config.ok()) return 0;
  const std::string json = config->ToJson(-1);
  bn::ConfigHash(json);
  bn::DifferingConfigKeys(json, "{}", &schema);
  bn::ResolveDatasetPaths(*config);
  return 0;
}
