// A fixed amount of shear for instruction counting under callgrind, where load from other
// processes on a shared machine does not matter (bench/profile.sh):
//   valgrind --tool=callgrind --toggle-collect='*measured_shear*'
//     shear_instructions N MU_P STEPS [steady]
// prints N × STEPS, the particle-steps inside measured_shear (the only collected function), so
// that instructions per particle-step = callgrind's total Ir / that number. The run starts
// from the cached prepared packing (bench/packing_cache.hpp) sheared past kWarmUpStrain (in the
// braked transient), or, with "steady", from the cached steady flow (steady_simulation: the
// record's phase, whose step also keeps the energy ledger). It also prints the CPU seconds of
// measured_shear (this thread's, so that other load on a shared core counts only through the
// core's slowdown: bench/lammps_ratio_protocols.py's steady set-up) and the FNV-1a hash of the
// whole checkpoint after the steps (an engine change that keeps every result bit-identical keeps
// it; compare before and after for the transient and the steady start, μp 0.4 and 0).
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "bench/packing_cache.hpp"
#include "engine/hash.hpp"

namespace {

[[gnu::noinline]] double measured_shear(granular::engine::Simulation& simulation, std::uint64_t steps) {
  return simulation.advance(steps).strain;
}

double thread_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  const bool steady = argc == 5 && std::string_view(argv[4]) == "steady";
  if (argc != 4 && !steady) {
    std::fprintf(stderr, "usage: shear_instructions N MU_P STEPS [steady]\n");
    return 2;
  }
  const int grains = std::atoi(argv[1]);
  const double friction = std::atof(argv[2]);
  const auto steps = static_cast<std::uint64_t>(std::atoll(argv[3]));
  granular::engine::Simulation simulation =
      steady ? granular::bench::steady_simulation(grains, friction, true)
             : granular::bench::sheared_simulation(grains, friction, true);
  const double cpu_start = thread_cpu_seconds();
  const double strain = measured_shear(simulation, steps);
  const double cpu_seconds = thread_cpu_seconds() - cpu_start;
  const std::string state_hash =
      granular::engine::hex16(granular::engine::fnv1a(simulation.checkpoint()));
  std::printf("particle_steps %llu strain %.6f cpu_seconds %.6f checkpoint_hash %s\n",
              static_cast<unsigned long long>(grains) * steps, strain, cpu_seconds,
              state_hash.c_str());
  return 0;
}
