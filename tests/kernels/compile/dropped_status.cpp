// Compiled, never run, by the ctest kernel_status_is_nodiscard: dropping a kernel's KernelStatus must not
// compile under the project's flags (-Werror=unused-result); the BN_KERNEL_CHECK and (void) forms must.
#include "kernels/voxel_downsample.h"
#include "src/sim/kernel_check.h"

namespace k = bn::kernels;

void Call(k::Span<const k::Point3f> points, k::VoxelScratch* scratch, k::Span<k::Point3f> out, std::size_t* n) {
  BN_KERNEL_CHECK(k::VoxelDownsample(points, 0.05f, scratch, out, n));
  if (k::VoxelDownsample(points, 0.05f, scratch, out, n) != k::KernelStatus::kOk) return;
#ifdef BN_DROP_STATUS
  k::VoxelDownsample(points, 0.05f, scratch, out, n);
#endif
}
