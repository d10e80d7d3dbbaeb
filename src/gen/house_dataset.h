#pragma once
// `batchnav gen-houses`: a complete synthetic dataset in the HM3D layout of ARCHITECTURE §4 —
// scenes/<id>/{<id>.glb, <id>.semantic.glb, <id>.semantic.txt, <id>.navmesh}, episodes/<split>/<split>.json.gz
// + content/<id>.json.gz, and a README.md saying the data is synthetic.
#include <cstdint>
#include <functional>
#include <string>

#include "src/core/status.h"
#include "src/data/episode.h"
#include "src/gen/episode_generator.h"
#include "src/nav/navmesh_settings.h"

namespace bn {

struct HouseDatasetConfig {
  std::string out_dir;
  int scenes = 20;
  int episodes_per_scene = 100;
  uint64_t seed = 0;
  std::string split = "val";
  std::string house_config_path;  // configs/house_rooms.yaml
  float detail_edge_m = 0;        // > 0: HouseConfig::detail_edge_m (finer meshes, the same houses)
  NavMeshSettings navmesh;        // the ObjectNav agent's
  // episodes and seed are set per house from the fields above. reject_ratio_below = 0.98 is part of the house
  // dataset's version (its files reproduce byte for byte): gen-episodes follows Habitat's rule instead.
  EpisodeGenConfig episodes = [] {
    EpisodeGenConfig e;
    e.reject_ratio_below = 0.98f;
    return e;
  }();
};

// Houses are generated in parallel; the output depends on the seed only. `progress` (optional) is called
// from the calling thread after each house with (houses done, total).
Status GenerateHouseDataset(const HouseDatasetConfig& config,
                            const std::function<void(int done, int total, const std::string& line)>& progress = {});

// The HM3D ObjectNav category ids (habitat-formats.md §2.3), so our episodes use the same goal ids.
void SetHm3dCategoryMaps(Dataset* dataset);

}  // namespace bn
