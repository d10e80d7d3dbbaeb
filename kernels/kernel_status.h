#pragma once
// KernelStatus: what a kernel returns when it can fail. Kernels never throw and never log; the caller
// (a src/ stage) turns a non-ok status into a bn::Status with context, or, where its buffers and shapes are
// sized from validated inputs, checks it with BN_KERNEL_CHECK (src/sim/kernel_check.h). [[nodiscard]]: a call
// that drops the status does not compile quietly.
#include <cstdint>

namespace bn::kernels {

enum class [[nodiscard]] KernelStatus : int32_t{
    kOk = 0,
    kInvalidArgument,  // shapes disagree, a parameter is out of range, an index is outside the grid
    kBufferTooSmall,   // a caller-provided output has too little capacity; the output is unspecified
};

inline const char* ToString(KernelStatus s) {
  switch (s) {
    case KernelStatus::kOk: return "ok";
    case KernelStatus::kInvalidArgument: return "invalid argument";
    case KernelStatus::kBufferTooSmall: return "buffer too small";
  }
  return "unknown";
}

}  // namespace bn::kernels
