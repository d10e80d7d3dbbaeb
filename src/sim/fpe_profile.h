#pragma once
// Per-kernel time accounting of the FPE stages. One FpeProfile per worker thread (no sharing, no atomics);
// the policy sums them for ProfileJson().
#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/cpu_clock.h"

namespace bn {

enum class FpeKernel : int {
  // map stage
  kVoxelMeans = 0,  // the frame's 0.05 m voxel means, straight from the depth image
  kSceneLayers,
  kNavigableRays,
  kTrajectory,
  kSeenObjects,
  // plan stage
  kCollectNavigable,
  kFrontiers,
  kFrontierClusters,  // SHF/LFG: DBSCAN over the frontier points
  kFrontierDistance,
  kTrajectoryMap,
  kSemanticMap,
  kObstacleMask,
  kFusion,
  kCostmap,
  kAStar,
  kControllerGrid,
  // act stage
  kFollower,
  kMapController,
  kCount
};

const char* FpeKernelName(FpeKernel kernel);
const char* FpeKernelStage(FpeKernel kernel);  // "map", "plan" or "act"

struct FpeProfile {
  std::array<double, static_cast<size_t>(FpeKernel::kCount)> seconds{};      // wall
  std::array<double, static_cast<size_t>(FpeKernel::kCount)> cpu_seconds{};  // the worker thread's CPU time
  std::array<int64_t, static_cast<size_t>(FpeKernel::kCount)> calls{};
  void Add(FpeKernel k, double wall_s, double cpu_s) {
    seconds[static_cast<size_t>(k)] += wall_s;
    cpu_seconds[static_cast<size_t>(k)] += cpu_s;
    calls[static_cast<size_t>(k)] += 1;
  }
  void Merge(const FpeProfile& o);
};

// Times one scope into a profile (nullptr: no timing), in wall and in thread CPU seconds: under load from
// other processes the wall time of a kernel grows while its CPU time does not.
class FpeTimer {
 public:
  FpeTimer(FpeProfile* profile, FpeKernel kernel)
      : profile_(profile),
        kernel_(kernel),
        start_(profile ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{}),
        cpu_start_(profile ? ThreadCpuSeconds() : 0.0) {}
  ~FpeTimer() { Stop(); }
  void Stop() {
    if (!profile_) return;
    profile_->Add(kernel_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(),
                  ThreadCpuSeconds() - cpu_start_);
    profile_ = nullptr;
  }
  FpeTimer(const FpeTimer&) = delete;
  FpeTimer& operator=(const FpeTimer&) = delete;

 private:
  FpeProfile* profile_;
  FpeKernel kernel_;
  std::chrono::steady_clock::time_point start_;
  double cpu_start_;
};

// {"map": {"backproject": {"s": .., "cpu_s": .., "calls": ..}, ...}, "plan": {...}, "act": {...}}
std::string FpeProfileJson(const FpeProfile& profile);

}  // namespace bn
