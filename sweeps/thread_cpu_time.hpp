#pragma once
// The CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID): what one run's simulation costs,
// whatever else the machine runs meanwhile. The engine is single-threaded, so a run's thread
// CPU time is its core-seconds. Used by the rate probe and the run executor.
#include <time.h>

namespace granular::sweeps {

inline double thread_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

}  // namespace granular::sweeps
