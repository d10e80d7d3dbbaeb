// What --resume reads back from a results folder: episodes.jsonl rows and run.json.
#include <cstdint>
#include <string>

#include "src/eval/results.h"
#include "src/eval/run_manifest.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(bn::fuzz::Bytes(data, size));
  auto row = bn::EpisodeRowFromJson(text);
  if (row.ok()) bn::EpisodeRowToJson(*row);
  auto manifest = bn::RunManifestFromJson(text, "run.json");
  if (manifest.ok()) bn::RunManifestToJson(*manifest);
  return 0;
}
