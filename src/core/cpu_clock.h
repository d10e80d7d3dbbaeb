#pragma once
// CPU-time clocks for profiles and benchmarks: on a shared machine CPU seconds do not grow while other
// processes hold the cores, so rates per CPU-second (images_per_cpu_s, agent_steps_per_cpu_s) compare across
// runs where wall-clock rates do not.

namespace bn {

// CPU seconds the calling thread has run (CLOCK_THREAD_CPUTIME_ID).
double ThreadCpuSeconds();

// CPU seconds every thread of the process has run (CLOCK_PROCESS_CPUTIME_ID).
double ProcessCpuSeconds();

}  // namespace bn
