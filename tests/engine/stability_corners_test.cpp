// The quick corners of the numerical stability suite (the full one is bench/stability.sh): tiny
// cells at the edges of the parameter space each have a pinned outcome, status and message: run
// stably to max_strain -- finite statistics, the wall carrying the imposed pressure, energy
// accounted for -- or stop `overlap_bound` at the linear law's validity bound with a message
// naming it. No corner may end `unstable` (NaN, a grain through a wall, the wall running away):
// that is a numerical failure. Never NaN in the results, never a run that does not end.
#include <cmath>
#include <string>

#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine::testing {
namespace {

struct Corner {
  const char* name;
  void (*apply)(RunParameters&);
  // What the corner must do: run stably to max_strain (`unconverged`, rel_tol 0) or stop
  // `overlap_bound`, with a message naming what it crossed (`message_has`).
  RunStatus expected = RunStatus::unconverged;
  const char* message_has = "max_strain";
};

void PrintTo(const Corner& corner, std::ostream* out) { *out << corner.name; }

// Whatever the corner, a run ends within this many steps (preparation is capped in time,
// shear by max_strain): more means a hang.
constexpr std::uint64_t kStepBudget = 3'000'000;
// Wall pressure and energy balance of a stable tiny run (40 grains, a strain window of 0.2):
// loose bounds that still catch a wall that does not hold P or energy that leaks. (The mean
// wall load of such a window scatters by ~5 %; bench/stability.sh checks 1 % on larger cells.)
constexpr double kPressureTolerance = 0.15;
constexpr double kEnergyTolerance = 0.05;

// The gaseous regime dilates the cell for a few strain units after shear starts: measure after it.
void long_window(RunParameters& p) {
  p.convergence.transient_strain = 3;
  p.convergence.min_strain = 1;
  p.convergence.max_strain = 8;
}

class StabilityCorner : public ::testing::TestWithParam<Corner> {};

TEST_P(StabilityCorner, RunsStablyOrStopsAtTheOverlapBoundWithAMessage) {
  RunParameters p = small_run();
  p.convergence.rel_tol = 0;  // run the whole window
  GetParam().apply(p);
  Simulation simulation(p);
  std::uint64_t steps = 0;
  while (!simulation.done() && steps < kStepBudget) steps = simulation.advance(10000).steps;
  ASSERT_TRUE(simulation.done()) << "no end after " << steps << " steps";

  const RunResults r = simulation.results();
  for (const Sample& s : r.series) {
    ASSERT_TRUE(std::isfinite(s.mu) && std::isfinite(s.H) && std::isfinite(s.phi)) << "NaN at strain " << s.strain;
  }
  ASSERT_EQ(r.status, GetParam().expected) << r.message;
  EXPECT_NE(r.message.find(GetParam().message_has), std::string::npos) << r.message;
  if (r.status == RunStatus::overlap_bound) {
    // Stopped at the crossing, before max_strain.
    EXPECT_LT(r.strain, p.convergence.max_strain);
    return;
  }
  EXPECT_EQ(r.status, RunStatus::unconverged) << r.message;  // rel_tol 0 runs to max_strain
  for (const Estimate* e : {&r.mu, &r.phi, &r.Z, &r.H, &r.I}) EXPECT_TRUE(std::isfinite(e->mean));
  EXPECT_NEAR(r.wall_pressure_ratio, 1.0, kPressureTolerance);
  EXPECT_LT(std::abs(r.energy_balance_residual), kEnergyTolerance);
  EXPECT_GT(r.phi.mean, 0.3);  // still a packing, not grains escaped through a wall
}

INSTANTIATE_TEST_SUITE_P(
    Corners, StabilityCorner,
    ::testing::Values(
        // S = 10 at I = 0.1 overlaps past the linear law's validity bound (0.5 r): this cell at
        // strain 0.50 (engine 8's tighter wall rows; seeds 2-6 cross at 0-0.34 strain, or, seed
        // 4, not within 2), so the corner runs up to 2 strain.
        Corner{"very_soft_S10",
               [](RunParameters& p) {
                 p.point.stiffness = 10;
                 p.convergence.max_strain = 2;
               },
               RunStatus::overlap_bound, "validity bound overlap_limit 0.5"},
        Corner{"stiff_S1e4",
               [](RunParameters& p) {
                 p.point.stiffness = 1e4;
                 // Stiff contacts load the wall in sharp impulses: over the default 0.2-strain
                 // window its mean load scatters by 5 % (tails to 15 %) from seed to seed, over
                 // 0.8 strain by 1 % (measured over 8 seeds).
                 p.convergence.max_strain = 0.9;
               }},
        Corner{"gaseous_I0_5",
               [](RunParameters& p) {
                 p.point.inertial_number = 0.5;
                 long_window(p);
               }},
        Corner{"slow_I1e_3",
               [](RunParameters& p) {
                 p.point.inertial_number = 1e-3;
                 p.convergence.transient_strain = 0.02;
                 p.convergence.min_strain = 0.02;
                 p.convergence.max_strain = 0.06;
                 p.measure.sample_strain = 0.005;
               }},
        Corner{"frictionless", [](RunParameters& p) { p.point.friction = 0; }},
        Corner{"friction_4", [](RunParameters& p) { p.point.friction = 4; }},
        Corner{"strong_damping_e0_14", [](RunParameters& p) { p.system.restitution = 0.14; }},
        Corner{"elastic_e1", [](RunParameters& p) { p.system.restitution = 1.0; }},
        Corner{"monodisperse", [](RunParameters& p) { p.system.polydispersity = 0; }},
        Corner{"polydispersity_0_5", [](RunParameters& p) { p.system.polydispersity = 0.5; }},
        Corner{"longest_dt", [](RunParameters& p) { p.system.dt_fraction = 0.05; }},
        Corner{"soft_gaseous_long_dt",
               [](RunParameters& p) {
                 p.point.stiffness = 10;
                 p.point.inertial_number = 0.5;
                 p.system.dt_fraction = 0.05;
                 long_window(p);
               },
               RunStatus::overlap_bound, "validity bound overlap_limit 0.5"}),
    [](const ::testing::TestParamInfo<Corner>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace granular::engine::testing
