#pragma once
// Process CPU time: the seconds every thread of the process has run. Rates per CPU-second (images_per_cpu_s,
// agent_steps_per_cpu_s) move much less than wall-clock rates when other processes share the cores.

namespace bn {

double ProcessCpuSeconds();

}  // namespace bn
