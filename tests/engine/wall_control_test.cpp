// The pressure-controlled top wall and the energy bookkeeping in steady shear.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::results_of;
using testing::run_to_end;
using testing::small_run;

TEST(WallControl, PreparationEndsWithTheGapNearTheRequestedHeight) {
  RunParameters p = small_run();
  Simulation simulation(p);
  while (simulation.progress().phase == Phase::preparing) simulation.advance(100);
  run_to_end(simulation);
  const RunResults r = simulation.results();
  // W is chosen from N, H and an assumed φ = 0.8; the real packing lands within 10 % of H.
  EXPECT_NEAR(r.H.mean / p.system.height, 1.0, 0.1);
  EXPECT_GT(r.wall_mass, 0.0);
}

// Shear at S = 1000 and the default dt with a fixed transient (max_transient_strain 0), run to
// max_strain (rel_tol 0), without the Γ̇ p.d.f.
RunParameters fixed_window_shear(double inertial_number, double friction, int grains, double height,
                                 double transient_strain, double max_strain) {
  RunParameters p;
  p.point.stiffness = 1000;
  p.point.inertial_number = inertial_number;
  p.point.friction = friction;
  p.system.grains = grains;
  p.system.height = height;
  p.convergence.transient_strain = transient_strain;
  p.convergence.max_transient_strain = 0;
  p.convergence.max_strain = max_strain;
  p.convergence.rel_tol = 0;
  p.measure.gamma_pdf = false;
  return p;
}

// A steady shear run of 200 grains at S = 1000, I = 0.03. A fixed transient: the test is about
// the wall's load and the energy ledger over a 3-strain window, which the steady-state tests
// might shorten or never open in a 200-grain cell.
RunResults run_steady_shear(double friction) {
  RunParameters p = fixed_window_shear(0.03, friction, 200, 10, 1, 4);
  p.system.bulk_margin = 2;
  return results_of(p);
}

// Both slow tests look at the same two runs: computed once.
const RunResults& steady_shear(double friction) {
  static const RunResults frictional = run_steady_shear(0.4);
  static const RunResults frictionless = run_steady_shear(0.0);
  return friction > 0 ? frictional : frictionless;
}

TEST(SlowWallControl, MeanWallPressureEqualsPWithinOnePercentInSteadyShear) {
  for (double friction : {0.4, 0.0}) {
    const RunResults& r = steady_shear(friction);
    EXPECT_NEAR(r.wall_pressure_ratio, 1.0, 0.01) << "mu_p " << friction;
    // Momentum balance: both walls carry the same shear stress within the errors.
    EXPECT_NEAR(r.mu_top.mean, r.mu_bot.mean, 3 * std::hypot(r.mu_top.error, r.mu_bot.error) + 1e-3)
        << "mu_p " << friction;
  }
}

TEST(SlowWallControl, WallWorkEqualsDissipationPlusStoredEnergyWithinOnePercent) {
  // The ledger evaluates the dissipation at full-step velocities (energy_ledger.hpp); without
  // that correction the residual was −1.1 % at this dt. Measured now: 5e-5 (μp = 0.4) and
  // 3e-4 (μp = 0). The bound is the design's 1 %.
  for (double friction : {0.4, 0.0}) {
    const RunResults& r = steady_shear(friction);
    EXPECT_LT(std::abs(r.energy_balance_residual), 0.01) << "mu_p " << friction;
  }
}


// The grains keep up with every change of V. During the transient V follows the dilating gap
// (V = I ⟨H⟩; H grows ~8 % at I = 0.2). Engine ≤ 7 changed V alone, and the grains' momentum,
// left behind the faster top wall, was paid back by the walls' imbalance over tens of strain:
// over this window the top wall slipped 0.058 and the bottom one 0.020 (mean of seeds 1-3), and
// μ_top − μ_bot was +0.018. The asymmetry moved to the bottom wall when the bottom wall was the
// moving one (docs/results/steady_state.md, section 8), so it was the lagging momentum, not the
// pressure-controlled wall. N 500, H 25, S 1000, μp 0, I 0.2, a fixed 5-strain transient, 25
// measured strain.
TEST(SlowWallControl, TheMovingWallSlipsNoMoreThanTheFixedOneOnceTheLayerHasDilated) {
  double asymmetry = 0, imbalance = 0;
  const int seeds = 3;
  for (int seed = 1; seed <= seeds; ++seed) {
    RunParameters p = fixed_window_shear(0.2, 0, 500, 25, 5, 30);
    p.system.seed = static_cast<std::uint64_t>(seed);
    const RunResults r = results_of(p);
    asymmetry += (r.slip_top - r.slip_bottom) / seeds;
    imbalance += r.wall_imbalance / seeds;
  }
  // Seed to seed the asymmetry scatters by ~0.015 and the imbalance by ~0.01.
  EXPECT_LT(std::abs(asymmetry), 0.02) << "slip_top - slip_bottom";
  EXPECT_LT(std::abs(imbalance), 0.01) << "mu_top - mu_bot";
}

}  // namespace
}  // namespace granular::engine
