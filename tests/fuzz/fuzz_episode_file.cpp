// Episode files (.json or .json.gz, split or content file): parse, validate, build the evaluator's episodes and
// write the file back, as `batchnav eval` and SaveDataset would.
#include <cstdint>

#include "src/data/episode.h"
#include "src/data/episode_io.h"
#include "src/data/gzip.h"
#include "src/eval/run_manifest.h"
#include "src/sim/episode_source.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(bn::fuzz::Bytes(data, size));
  if (bn::LooksGzipped(text)) {
    auto inflated = bn::GunzipBytes(text, "fuzz.json.gz");
    if (!inflated.ok()) return 0;
    text = std::move(*inflated);
  }
  bn::Dataset ds;
  if (!bn::ParseDatasetFile(text, "fuzz.json.gz", "", &ds).ok()) return 0;
  bn::ValidateEpisodes(ds);
  auto episodes = bn::BuildRunEpisodes(ds, "/nonexistent/scenes", -1);
  if (episodes.ok()) bn::EpisodeListHash(*episodes, episodes->size());
  if (!ds.files.empty()) (void)bn::DatasetFileJson(ds, 0);
  bn::Dataset derived = ds;
  derived.files.clear();
  (void)bn::AssignContentLayout(&derived);
  return 0;
}
