#pragma once
// BN_KERNEL_CHECK(call): a kernel call inside a step stage. The stages size every buffer from the validated
// config and the grid shapes, so a kernel that reports an error there is a bug in the stage, not bad input. A
// Debug build (or any build with -DBN_KERNEL_CHECKS) aborts naming the call, its file:line and the status; a
// Release build drops the status, so the hot loop does not branch on it.
#include "kernels/kernel_status.h"

namespace bn {

[[noreturn]] void KernelCheckFailed(const char* call, const char* file, int line, kernels::KernelStatus status);

}  // namespace bn

#if !defined(NDEBUG) || defined(BN_KERNEL_CHECKS)
#define BN_KERNEL_CHECK(call)                                                \
  do {                                                                       \
    const ::bn::kernels::KernelStatus bn_kernel_status_ = (call);            \
    if (bn_kernel_status_ != ::bn::kernels::KernelStatus::kOk) {             \
      ::bn::KernelCheckFailed(#call, __FILE__, __LINE__, bn_kernel_status_); \
    }                                                                        \
  } while (0)
#else
#define BN_KERNEL_CHECK(call) static_cast<void>(call)
#endif
