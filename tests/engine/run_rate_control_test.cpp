// The top wall's speed over the shear (engine/run/rate_control.hpp): every change of V carries
// the grains' affine flow with it, the transient's V = c I ⟨H⟩ over the later half of its samples,
// the brake's release rule, and the rate hold's factor, window by window.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/dynamics/integrator.hpp"
#include "engine/run/rate_control.hpp"
#include "tests/engine/dem_fixture.hpp"

namespace granular::engine::run {
namespace {

using testing::make_system;

// Three free grains at y = 1, 2, 3 in a gap of H = 4, each with a fluctuation of 0.1 in x, the top
// wall moving at V = 0.4 (γ̇ = 0.1).
System sheared_column(double friction) {
  testing::LawSpec law;
  law.friction = friction;
  System s = make_system({{1, 1, 0.4, 0.1}, {3, 2, 0.4, 0.1}, {5, 3, 0.4, 0.1}}, {}, 8, 4, law);
  s.constants.pressure = 1;
  s.top.vx = 0.4;
  return s;
}

RunParameters transient_of(double transient_strain, double max_transient_strain, double max_strain) {
  RunParameters p;
  p.point.inertial_number = 0.1;
  p.convergence.transient_strain = transient_strain;
  p.convergence.max_transient_strain = max_transient_strain;
  p.convergence.max_strain = max_strain;
  p.measure.sample_strain = 0.01;
  return p;
}

// H_k = start + slope_per_strain · k · sample_strain, for k < n.
std::vector<double> gap(std::size_t n, double start, double slope_per_strain, double sample_strain = 0.01) {
  std::vector<double> H(n);
  for (std::size_t k = 0; k < n; ++k) H[k] = start + slope_per_strain * static_cast<double>(k) * sample_strain;
  return H;
}

// The note of the brake's release at this strain of the transient, or "(braked)" while it goes on.
std::string release(double strain, const std::vector<double>& transient_H, const RunParameters& parameters) {
  return brake_release(strain, transient_H, parameters).value_or("(braked)");
}

TEST(RateControl, AChangeOfWallSpeedGivesEveryFreeGrainTheAffineIncrement) {
  System s = sheared_column(0.4);
  change_wall_speed(s, 0.8, true);
  EXPECT_DOUBLE_EQ(s.top.vx, 0.8);
  // u += (V' − V)(y − y_bottom)/H = 0.1 y, ω += −(V' − V)/(2H) = −0.05
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(s.bodies.vx[i], 0.1 + 0.1 * s.bodies.y[i]) << i;
    EXPECT_DOUBLE_EQ(s.bodies.omega[i], -0.05) << i;
  }
}

TEST(RateControl, AFrictionlessGrainNeverRotates) {
  System s = sheared_column(0);
  change_wall_speed(s, 0.8, false);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s.bodies.omega[i], 0.0) << i;
  EXPECT_DOUBLE_EQ(s.bodies.vx[2], 0.1 + 0.3);
}

TEST(RateControl, ShearStartsFromTheAffineFlowUnderTheBrake) {
  System s = sheared_column(0.4);
  s.top.vx = 0;
  start_braked_shear(s, 0.1, 8, true);
  // V = I H, c = P W / (γ̇ d)
  EXPECT_DOUBLE_EQ(s.top.vx, 0.4);
  EXPECT_DOUBLE_EQ(s.top.drag, 80);
  EXPECT_DOUBLE_EQ(transient_wall_drag(8, 0.1), 80);
  EXPECT_DOUBLE_EQ(s.bodies.vx[0], 0.1 + 0.1);
  EXPECT_DOUBLE_EQ(s.bodies.omega[0], -0.05);
}

TEST(RateControl, TheRateHoldsRescalingMultipliesCAndReturnsTheKineticEnergyItGave) {
  System s = sheared_column(0.4);
  RateControl control;
  control.correction = 1.2;
  const double before = kinetic_energy(s);
  const double work = rescale_wall_speed(s, control, 1.1, true);
  EXPECT_DOUBLE_EQ(control.correction, 1.2 * 1.1);
  EXPECT_DOUBLE_EQ(s.top.vx, 0.4 * 1.1);
  EXPECT_DOUBLE_EQ(work, kinetic_energy(s) - before);
  EXPECT_GT(work, 0);
}

TEST(RateControl, TheTransientsVIsCITimesTheMeanGapOfTheLaterHalfOfItsSamples) {
  const RunParameters p = transient_of(1, 25, 10);
  RateControl control;
  EXPECT_FALSE(transient_wall_speed(control, p));
  control.correction = 1.5;
  control.transient_H = {10, 12, 14, 16, 18};
  // the later half: the last (5 + 1)/2 = 3 samples, mean 16
  EXPECT_DOUBLE_EQ(*transient_wall_speed(control, p), 1.5 * 0.1 * 16);
  // ... at most one transient_strain of samples (here 2)
  EXPECT_DOUBLE_EQ(*transient_wall_speed(control, transient_of(0.02, 25, 10)), 1.5 * 0.1 * 17);
  EXPECT_EQ(transient_window_samples(transient_of(0.02, 25, 10)), 2u);
  EXPECT_EQ(transient_window_samples(transient_of(0.001, 25, 10)), 1u);
}

TEST(RateControl, TheGapSlopeIsTakenOverTheLastStrainOfTheTransient) {
  const RunParameters p = transient_of(2, 25, 10);
  EXPECT_NEAR(gap_slope_per_strain(gap(300, 20, 0.5), p), 0.5, 1e-9);
  // A rise before the last 1 strain (100 samples) does not count.
  std::vector<double> H = gap(200, 20, 5);
  for (double& h : H) h = std::min(h, 25.0);
  EXPECT_NEAR(gap_slope_per_strain(H, p), 0.0, 1e-12);
  EXPECT_EQ(gap_slope_per_strain(std::vector<double>{20}, p), 0.0);
}

TEST(RateControl, TheBrakeIsReleasedOnceTheLayerHasSettledAfterTransientStrain) {
  const RunParameters p = transient_of(1, 25, 10);
  EXPECT_EQ(release(0.99, gap(99, 20, 0), p), "(braked)");
  EXPECT_EQ(release(1.0, gap(100, 20, 0.09), p).rfind("wall brake released at strain 1 (the layer settled: H moves 0.09", 0),
            0u);
  EXPECT_EQ(release(1.0, gap(100, 20, 0.11), p), "(braked)");
  EXPECT_EQ(release(1.0, gap(100, 20, -0.11), p), "(braked)");
}

TEST(RateControl, ALayerThatDoesNotSettleIsReleasedAtHalfOfMaxStrainOrAtMaxTransientStrain) {
  const RunParameters p = transient_of(1, 25, 10);
  EXPECT_EQ(release(5.49, gap(549, 20, 1), p), "(braked)");
  EXPECT_EQ(release(5.5, gap(550, 20, 1), p),
            "wall brake released at strain 5.5 (half of max_strain: H still moves 1 d per strain)");
  EXPECT_EQ(release(3, gap(300, 20, 1), transient_of(1, 3, 10)),
            "wall brake released at strain 3 (max_transient_strain: H still moves 1 d per strain)");
}

TEST(RateControl, WithTheTruncationOffTheRecordStartsAtTransientStrainWithoutANote) {
  const RunParameters p = transient_of(1, 0, 10);
  EXPECT_EQ(release(0.99, gap(99, 20, 1), p), "(braked)");
  EXPECT_EQ(release(1.0, gap(100, 20, 1), p), "");
}

TEST(RateControl, TheRateHoldActsOncePerWindowOfAQuarterStrain) {
  EXPECT_EQ(hold_window_samples(0.01), 25u);
  EXPECT_EQ(hold_window_samples(0.3), 1u);
  std::vector<double> I(24, 0.05);
  EXPECT_FALSE(rate_hold_factor(I, 0.1, 0.01));
  I.push_back(0.05);
  EXPECT_TRUE(rate_hold_factor(I, 0.1, 0.01));
  I.push_back(0.05);
  EXPECT_FALSE(rate_hold_factor(I, 0.1, 0.01));
  EXPECT_FALSE(rate_hold_factor(std::vector<double>{}, 0.1, 0.01));
}

TEST(RateControl, TheRateHoldsFactorIsTheSquareRootOfTheWindowsOffsetWithinTenPercent) {
  // (I/Ī)^½
  EXPECT_NEAR(*rate_hold_factor(std::vector<double>(25, 0.1 / 1.0404), 0.1, 0.01), 1.02, 1e-12);
  EXPECT_NEAR(*rate_hold_factor(std::vector<double>(25, 0.1 * 1.0404), 0.1, 0.01), 1 / 1.02, 1e-12);
  EXPECT_DOUBLE_EQ(*rate_hold_factor(std::vector<double>(25, 0.1), 0.1, 0.01), 1.0);
  // each step within [1/1.1, 1.1]
  EXPECT_DOUBLE_EQ(*rate_hold_factor(std::vector<double>(25, 0.01), 0.1, 0.01), kRateHoldStep);
  EXPECT_DOUBLE_EQ(*rate_hold_factor(std::vector<double>(25, 1.0), 0.1, 0.01), 1 / kRateHoldStep);
  // A window sheared backwards, or not at all, has no rate to hold.
  EXPECT_FALSE(rate_hold_factor(std::vector<double>(25, 0.0), 0.1, 0.01));
  EXPECT_FALSE(rate_hold_factor(std::vector<double>(25, -0.1), 0.1, 0.01));
}

TEST(RateControl, TheRateHoldLooksAtTheLastWindowOnly) {
  std::vector<double> I(25, 1.0);
  I.insert(I.end(), 25, 0.1);
  EXPECT_DOUBLE_EQ(*rate_hold_factor(I, 0.1, 0.01), 1.0);
  // within the window, the mean counts
  std::vector<double> mixed(25, 0.1);
  mixed[0] = 0.1 + 24 * 0.001;
  for (std::size_t k = 1; k < 25; ++k) mixed[k] -= 0.001;
  EXPECT_NEAR(*rate_hold_factor(mixed, 0.1, 0.01), 1.0, 1e-12);
}

}  // namespace
}  // namespace granular::engine::run
