#include "src/sim/kernel_check.h"

#include <cstdio>
#include <cstdlib>

namespace bn {

void KernelCheckFailed(const char* call, const char* file, int line, kernels::KernelStatus status) {
  std::fprintf(stderr, "%s:%d: kernel failed (%s): %s\n", file, line, kernels::ToString(status), call);
  std::abort();
}

}  // namespace bn
