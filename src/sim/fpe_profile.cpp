#include "src/sim/fpe_profile.h"

#include <cstdio>

namespace bn {

const char* FpeKernelName(FpeKernel kernel) {
  switch (kernel) {
    case FpeKernel::kVoxelMeans: return "voxel_means";
    case FpeKernel::kSceneLayers: return "scene_layers";
    case FpeKernel::kNavigableRays: return "navigable_rays";
    case FpeKernel::kTrajectory: return "trajectory";
    case FpeKernel::kSeenObjects: return "seen_objects";
    case FpeKernel::kCollectNavigable: return "collect_navigable";
    case FpeKernel::kFrontiers: return "frontiers";
    case FpeKernel::kFrontierClusters: return "frontier_clusters";
    case FpeKernel::kFrontierDistance: return "frontier_distance";
    case FpeKernel::kTrajectoryMap: return "trajectory_map";
    case FpeKernel::kSemanticMap: return "semantic_map";
    case FpeKernel::kObstacleMask: return "obstacle_mask";
    case FpeKernel::kFusion: return "fusion";
    case FpeKernel::kCostmap: return "costmap";
    case FpeKernel::kAStar: return "astar";
    case FpeKernel::kControllerGrid: return "controller_grid";
    case FpeKernel::kFollower: return "gt_follower";
    case FpeKernel::kMapController: return "map_controller";
    case FpeKernel::kCount: break;
  }
  return "unknown";
}

const char* FpeKernelStage(FpeKernel kernel) {
  if (kernel <= FpeKernel::kSeenObjects) return "map";
  if (kernel <= FpeKernel::kControllerGrid) return "plan";
  return "act";
}

void FpeProfile::Merge(const FpeProfile& o) {
  for (size_t i = 0; i < seconds.size(); ++i) {
    seconds[i] += o.seconds[i];
    cpu_seconds[i] += o.cpu_seconds[i];
    calls[i] += o.calls[i];
  }
}

std::string FpeProfileJson(const FpeProfile& profile) {
  std::string out = "{";
  const char* stages[] = {"map", "plan", "act"};
  for (int st = 0; st < 3; ++st) {
    out += std::string(st ? ", " : "") + "\"" + stages[st] + "\": {";
    bool first = true;
    for (int k = 0; k < static_cast<int>(FpeKernel::kCount); ++k) {
      const FpeKernel kernel = static_cast<FpeKernel>(k);
      if (std::string(FpeKernelStage(kernel)) != stages[st]) continue;
      char buf[200];
      const size_t i = static_cast<size_t>(k);
      std::snprintf(buf, sizeof(buf), "%s\"%s\": {\"s\": %.6f, \"cpu_s\": %.6f, \"calls\": %lld}", first ? "" : ", ",
                    FpeKernelName(kernel), profile.seconds[i], profile.cpu_seconds[i],
                    static_cast<long long>(profile.calls[i]));
      out += buf;
      first = false;
    }
    out += "}";
  }
  return out + "}";
}

}  // namespace bn
