// A fixed amount of shear for instruction counting under callgrind, where load from other
// processes on a shared machine does not matter (bench/profile.sh):
//   valgrind --tool=callgrind --toggle-collect='*measured_shear*'
//     shear_instructions N MU_P STEPS [steady]
// prints N × STEPS, the particle-steps inside measured_shear (the only collected function), so
// that instructions per particle-step = callgrind's total Ir / that number. The run starts
// from the cached prepared packing (bench/packing_cache.hpp) sheared past kWarmUpStrain (in the
// braked transient), or, with "steady", from the cached steady flow (steady_simulation: the
// record's phase, whose step also keeps the energy ledger).
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "bench/packing_cache.hpp"

namespace {

[[gnu::noinline]] double measured_shear(granular::engine::Simulation& simulation, std::uint64_t steps) {
  return simulation.advance(steps).strain;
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
  const double strain = measured_shear(simulation, steps);
  std::printf("particle_steps %llu strain %.6f\n", static_cast<unsigned long long>(grains) * steps, strain);
  return 0;
}
