// Γ̇ from each grain's displacement since the previous sample (MeasureParameters::
// gamma_displacement, docs/results/definitions.md): measured when asked for without changing a
// bit of anything else, and, at low I, a smaller spread than with instantaneous velocities.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::small_run;

TEST(Simulation, TheDisplacementGammaIsMeasuredWhenAskedAndChangesNothingElse) {
  RunParameters asked = small_run();
  asked.measure.gamma_displacement = true;
  const RunResults r = testing::results_of(asked), plain = testing::results_of(small_run());
  EXPECT_TRUE(std::isnan(plain.dGamma_displacement) &&
              std::isnan(plain.dGamma_displacement_mean_rate));
  ASSERT_TRUE(std::isfinite(r.dGamma_displacement) &&
              std::isfinite(r.dGamma_displacement_mean_rate));
  // Every other number, the histogram and the series, bit for bit.
  RunResults without = r;
  without.dGamma_displacement = plain.dGamma_displacement;
  without.dGamma_displacement_mean_rate = plain.dGamma_displacement_mean_rate;
  testing::expect_identical(without, plain);
}

TEST(Simulation, AtLowIVelocitiesAveragedBetweenSamplesSpreadGammaLessThanInstantaneousOnes) {
  // Frictionless, S 100, I 3·10⁻³: Δt between samples = sample_strain/I ≈ 6.7 T. The fast
  // velocity fluctuations (∝ √I) average out over Δt, the shear (∝ I) does not: the spread of Γ̇
  // over the flow's mean rate falls. (Each sample's own rate, dGamma's normalisation, is
  // dominated by the samples whose rate comes near 0, in either reading: compared over the mean
  // rate, like for like.)
  RunParameters slow = small_run(0.0);
  slow.point.inertial_number = 3e-3;
  slow.measure.gamma_displacement = true;
  slow.measure.gamma_mean_rate = true;
  const RunResults r = testing::results_of(slow);
  ASSERT_TRUE(std::isfinite(r.dGamma_mean_rate) && std::isfinite(r.dGamma_displacement_mean_rate));
  EXPECT_LT(r.dGamma_displacement_mean_rate, 0.8 * r.dGamma_mean_rate);
  EXPECT_TRUE(std::isfinite(r.dGamma_displacement));
}

}  // namespace
}  // namespace granular::engine
