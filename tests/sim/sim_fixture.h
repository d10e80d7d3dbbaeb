#pragma once
// The episodes the step and scheduler tests run: the generated 2-house x 4-episode dataset (houses A, B;
// episodes 0-3 in A, 4-7 in B, in file order).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "src/data/episode_io.h"
#include "src/sim/episode_source.h"
#include "tests/common/test_datasets.h"

namespace bn::testing {

inline std::vector<RunEpisode> TwoHouseEpisodes(int64_t max_episodes = -1) {
  const std::string root = CachedHouseDataset(2, 4, 1);
  auto dataset = LoadDataset(root + "/episodes/val/val.json.gz");
  EXPECT_TRUE(dataset.ok()) << dataset.status().ToString();
  if (!dataset.ok()) return {};
  auto episodes = BuildRunEpisodes(*dataset, root + "/scenes", max_episodes);
  EXPECT_TRUE(episodes.ok()) << episodes.status().ToString();
  return episodes.ok() ? std::move(*episodes) : std::vector<RunEpisode>{};
}

// A simulator with a small camera.
inline std::unique_ptr<BatchSimulator> SmallSimulator(int slots, int max_steps = 500) {
  SimConfig config;
  config.camera.width = 64;
  config.camera.height = 48;
  config.max_steps = max_steps;
  auto sim = BatchSimulator::Create(config, slots);
  EXPECT_TRUE(sim.ok()) << sim.status().ToString();
  return sim.ok() ? std::move(*sim) : nullptr;
}

}  // namespace bn::testing
