#pragma once
// CPU-time clocks for profiles and benchmarks: on a shared machine a thread's CPU seconds do not grow while
// other processes hold the cores, so they compare across runs where wall seconds do not.

namespace bn {

// CPU seconds the calling thread has run (CLOCK_THREAD_CPUTIME_ID).
double ThreadCpuSeconds();

// CPU seconds all threads of the process have run (CLOCK_PROCESS_CPUTIME_ID).
double ProcessCpuSeconds();

}  // namespace bn
