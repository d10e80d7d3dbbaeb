// BN_KERNEL_CHECK: with checks on (Debug builds, -DBATCHNAV_KERNEL_CHECKS=ON, or as here BN_KERNEL_CHECKS before
// the include) a failing kernel aborts naming the call, its file:line and the status; a kOk call goes on.
#define BN_KERNEL_CHECKS 1
#include "src/sim/kernel_check.h"

#include <gtest/gtest.h>

#include <vector>

#include "kernels/voxel_downsample.h"

namespace bn {
namespace {

namespace k = bn::kernels;

TEST(KernelCheck, AnOkCallGoesOn) {
  const std::vector<k::Point3f> points = {{0.01f, 0.01f, 0.01f}, {0.02f, 0.02f, 0.02f}, {1.0f, 1.0f, 1.0f}};
  std::vector<k::Point3f> out(points.size());
  k::VoxelScratch scratch;
  size_t n = 0;
  BN_KERNEL_CHECK(k::VoxelDownsample(points, 0.05f, &scratch, out, &n));
  EXPECT_EQ(n, 2u);
}

TEST(KernelCheckDeathTest, AFailingCallAbortsNamingTheCallAndTheStatus) {
  const std::vector<k::Point3f> points = {{0, 0, 0}, {1, 1, 1}};
  std::vector<k::Point3f> too_short(1);
  k::VoxelScratch scratch;
  size_t n = 0;
  EXPECT_DEATH(BN_KERNEL_CHECK(k::VoxelDownsample(points, 0.05f, &scratch, too_short, &n)),
               "kernel_check_test.cpp:[0-9]+: kernel failed \\(buffer too small\\): k::VoxelDownsample\\(points");
  EXPECT_DEATH(BN_KERNEL_CHECK(k::VoxelDownsample(points, 0.0f, &scratch, too_short, &n)),
               "kernel failed \\(invalid argument\\)");
}

}  // namespace
}  // namespace bn
