// The engine's step count of a run before it runs (engine/cost.hpp): dt exactly the run's own,
// dt from S and e as the clipped spring-dashpot gives it, and 1/(I dt) steps per unit strain.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/contact/restitution.hpp"
#include "engine/cost.hpp"
#include "engine/dynamics/cell_builder.hpp"
#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::small_run;

TEST(Cost, TimeStepIsExactlyTheOneTheSimulationIntegratesWith) {
  for (std::uint64_t seed : {1u, 7u, 12345u}) {
    for (double polydispersity : {0.0, 0.2, 0.5}) {
      RunParameters p = small_run();
      p.system.seed = seed;
      p.system.polydispersity = polydispersity;
      EXPECT_EQ(time_step(p), Simulation(p).results().dt) << "seed " << seed << ", w " << polydispersity;
    }
  }
}

TEST(Cost, TimeStepFollowsTheContactTimeOfTheLightestPair) {
  RunParameters p = small_run();
  p.system.restitution = 1.0;  // no damping: t_c = π sqrt(m_r/k_n) exactly
  const double undamped = time_step(p);
  p.point.stiffness *= 4;  // t_c ∝ 1/sqrt(k_n)
  EXPECT_NEAR(time_step(p), undamped / 2, 1e-15);
  // m_r ≥ the two lightest possible grains' (d = 1 − w, mass (1 − w)²/⟨d²⟩ ≥ (1 − w)²/(1 + w)²)
  const double w = p.system.polydispersity;
  const double lightest_possible = (1 - w) * (1 - w) / ((1 + w) * (1 + w)) / 2;
  EXPECT_GE(undamped, p.system.dt_fraction * std::numbers::pi * std::sqrt(lightest_possible / 100.0));
  EXPECT_LE(undamped, p.system.dt_fraction * std::numbers::pi * std::sqrt(0.5 / 100.0) * 1.5);
}

TEST(Cost, DampingUsesTheClippedRestitutionNotTheUnclippedFormula) {
  RunParameters p = small_run();
  p.system.restitution = 1.0;
  const double undamped = time_step(p);
  p.system.restitution = 0.5;
  const double damped = time_step(p);
  // t_c = π / (ω₀ sqrt(1 − ζ²)) with ζ of the clipped contact, not the unclipped
  // −ln e / sqrt(π² + ln² e) = 0.2155 (which would give e = 0.55 once the force is clipped)
  const double zeta = contact::damping_ratio(0.5);
  EXPECT_NEAR(damped / undamped, 1 / std::sqrt(1 - zeta * zeta), 1e-12);
  const double log_e = std::log(0.5);
  const double unclipped = -log_e / std::sqrt(std::numbers::pi * std::numbers::pi + log_e * log_e);
  EXPECT_GT(std::abs(zeta - unclipped), 0.01);
}

TEST(Cost, StepsPerUnitStrainAreOneOverIdt) {
  RunParameters p = small_run();
  EXPECT_DOUBLE_EQ(steps_per_strain(p), 1 / (p.point.inertial_number * time_step(p)));
  const double at_tenth = steps_per_strain(p);
  p.point.inertial_number /= 10;
  EXPECT_NEAR(steps_per_strain(p), 10 * at_tenth, 1e-9 * at_tenth);
  EXPECT_DOUBLE_EQ(shear_particle_steps(p, 3.0), p.system.grains * 3.0 * steps_per_strain(p));
}

TEST(Cost, PredictedStepsMatchTheStepsARunTakes) {
  RunParameters p = small_run();
  p.convergence.rel_tol = 0;  // runs to max_strain
  Simulation simulation(p);
  testing::run_to_end(simulation);
  const RunResults r = simulation.results();
  // shear steps = strain / (I dt) when V holds γ̇ at I; V is adapted to ⟨H⟩ during the transient,
  // so the count agrees within a few per cent, not exactly
  EXPECT_NEAR(static_cast<double>(r.steps), r.strain * steps_per_strain(p), 0.05 * r.strain * steps_per_strain(p));
}

}  // namespace
}  // namespace granular::engine
