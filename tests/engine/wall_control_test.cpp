// The pressure-controlled top wall and the energy bookkeeping in steady shear.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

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

// A steady shear run of 200 grains at S = 1000, I = 0.03.
RunResults steady_shear(double dt_fraction, double friction) {
  RunParameters p;
  p.point.stiffness = 1000;
  p.point.inertial_number = 0.03;
  p.point.friction = friction;
  p.system.grains = 200;
  p.system.height = 10;
  p.system.bulk_margin = 2;
  p.system.dt_fraction = dt_fraction;
  p.convergence.transient_strain = 1;
  p.convergence.max_strain = 4;
  p.convergence.rel_tol = 0;
  p.measure.gamma_pdf = false;
  Simulation simulation(p);
  run_to_end(simulation);
  return simulation.results();
}

TEST(SlowWallControl, MeanWallPressureEqualsPWithinOnePercentInSteadyShear) {
  for (double friction : {0.4, 0.0}) {
    const RunResults r = steady_shear(0.02, friction);
    EXPECT_NEAR(r.wall_pressure_ratio, 1.0, 0.01) << "mu_p " << friction;
    // Momentum balance: both walls carry the same shear stress within the errors.
    EXPECT_NEAR(r.mu_top.mean, r.mu_bot.mean, 3 * std::hypot(r.mu_top.error, r.mu_bot.error) + 1e-3)
        << "mu_p " << friction;
  }
}

TEST(SlowWallControl, WallWorkEqualsDissipationPlusStoredEnergyWithinOnePercent) {
  // The dashpot sees half-step velocities, so the dissipation it reports is O(ζ ω dt) high:
  // residual −1.1 % at dt_fraction 0.02, −0.6 % at 0.01 (I = 0.03, μp = 0.4), halving with dt
  // as a discretisation error must. Checked at 0.01.
  for (double friction : {0.4, 0.0}) {
    const RunResults r = steady_shear(0.01, friction);
    EXPECT_LT(std::abs(r.energy_balance_residual), 0.01) << "mu_p " << friction;
  }
}

}  // namespace
}  // namespace granular::engine
