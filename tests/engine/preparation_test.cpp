// A prepared packing is reused only by a run whose preparation would have made the same bits.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::small_run;

std::vector<std::byte> prepared_packing(const RunParameters& parameters) {
  Simulation simulation(parameters);
  while (simulation.progress().phase == Phase::preparing) simulation.advance(200);
  return simulation.prepared_packing();
}

struct Change {
  const char* field;
  std::function<void(RunParameters&)> apply;
};

// Every parameter the preparation reads: dt (dt_fraction, restitution, S), the wall's mass, the
// contact law (S, k_t/k_n, e, μp) and the cell (grains, height, polydispersity, seed).
const std::vector<Change> kPreparationChanges = {
    {"dt_fraction", [](RunParameters& p) { p.system.dt_fraction = 0.01; }},
    {"wall_mass_ratio", [](RunParameters& p) { p.system.wall_mass_ratio = 2.0; }},
    {"restitution", [](RunParameters& p) { p.system.restitution = 0.9; }},
    {"kt_over_kn", [](RunParameters& p) { p.system.kt_over_kn = 0.25; }},
    {"S", [](RunParameters& p) { p.point.stiffness = 200; }},
    {"mu_p", [](RunParameters& p) { p.point.friction = 0.1; }},
    {"grains", [](RunParameters& p) { p.system.grains = 41; }},
    {"height", [](RunParameters& p) { p.system.height = 7; }},
    {"polydispersity", [](RunParameters& p) { p.system.polydispersity = 0.1; }},
    {"seed", [](RunParameters& p) { p.system.seed = 2; }},
};

TEST(PreparedPacking, IsRefusedByARunWithAnotherPreparationNamingTheField) {
  const std::vector<std::byte> packing = prepared_packing(small_run());
  ASSERT_FALSE(packing.empty());
  for (const Change& change : kPreparationChanges) {
    RunParameters other = small_run();
    change.apply(other);
    try {
      Simulation reused(other, packing);
      ADD_FAILURE() << "a packing made with another " << change.field << " was accepted";
    } catch (const CheckpointError& error) {
      EXPECT_NE(std::string(error.what()).find(std::string(change.field) + " = "), std::string::npos)
          << change.field << ": " << error.what();
    }
  }
}

TEST(PreparedPacking, IsAcceptedWhateverTheShearAndTheMeasurement) {
  const std::vector<std::byte> packing = prepared_packing(small_run());
  RunParameters other = small_run();
  other.point.inertial_number = 0.05;
  other.system.bulk_margin = 2.0;
  other.convergence.max_strain = 0.5;
  other.convergence.rel_tol = 0.02;
  other.measure.sample_strain = 0.01;
  other.measure.gamma_pdf = false;
  Simulation reused(other, packing);
  EXPECT_EQ(reused.progress().phase, Phase::transient);
}

}  // namespace
}  // namespace granular::engine
