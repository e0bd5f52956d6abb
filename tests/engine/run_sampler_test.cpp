// One sample's measurements (engine/run/sampler.hpp): μ at each wall from the force sums since
// the last sample, the mean profile that fluctuations are taken against while recording, and the
// overlaps, springs and momentum read off the listed pairs and the free grains.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "engine/run/sampler.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "tests/engine/dem_fixture.hpp"

namespace granular::engine::run {
namespace {

using testing::make_system;

// Four free grains in a cell 8 wide and 6 tall under P = 1; grains 0 and 1 overlap by 0.1 d.
System small_cell() {
  System s = make_system({{1, 2, 0.5, 0.3}, {1.9, 2, 0.5, -0.1}, {5, 3, 0.5, 0.2}, {5, 4.5, 0.4, 0.5}}, {}, 8, 6, {});
  s.constants.pressure = 1;
  s.top.vx = 0.6;
  return s;
}

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

TEST(Sampler, WallForceSumsAddEachStepsForces) {
  System s = small_cell();
  s.top.force_x = -2;
  s.top.force_y = 8;
  s.bottom.force_x = 1;
  s.bottom.force_y = -8;
  WallForceSums walls;
  walls.add(s);
  walls.add(s);
  EXPECT_EQ(walls.steps, 2u);
  EXPECT_EQ(walls.top_fx, -4);
  EXPECT_EQ(walls.top_fy, 16);
  EXPECT_EQ(walls.bottom_fx, 2);
  EXPECT_EQ(walls.bottom_fy, -16);
}

TEST(Sampler, MuAtEachWallIsItsMeanShearForceOverTheLoad) {
  System s = small_cell();
  CellGrid grid;
  testing::prime<false>(s, grid);
  const WallForceSums walls{-12, 80, 6, -80, 10};
  RunParameters p;
  p.point.friction = 0;
  p.system.bulk_margin = 1;
  const SampleMeasures m = Sampler().measure(s, walls, p, nullptr);
  // μ = τ/P: the grains drag the top wall back (−x) and the bottom one forward; P W = 8.
  EXPECT_DOUBLE_EQ(m.mu_top, 12.0 / (8 * 10));
  EXPECT_DOUBLE_EQ(m.mu_bot, 6.0 / (8 * 10));
  EXPECT_DOUBLE_EQ(m.mu, 0.5 * (m.mu_top + m.mu_bot));
  EXPECT_DOUBLE_EQ(m.H, 6);
}

TEST(Sampler, WhileRecordingTheSampleJoinsTheMeanProfileFirst) {
  System s = small_cell();
  CellGrid grid;
  testing::prime<false>(s, grid);
  RunParameters p;
  p.point.friction = 0;
  p.system.bulk_margin = 1;
  const WallForceSums walls{0, 0, 0, 0, 1};
  const Sampler sampler;
  measure::VelocityProfile mean;
  const SampleMeasures first = sampler.measure(s, walls, p, &mean);
  EXPECT_EQ(sum(mean.count), 4);
  // One sample: its own profile is the mean, so δE_k is the transient's.
  EXPECT_DOUBLE_EQ(first.dEk, sampler.measure(s, walls, p, nullptr).dEk);
  const SampleMeasures second = sampler.measure(s, walls, p, &mean);
  EXPECT_EQ(sum(mean.count), 8);
  EXPECT_DOUBLE_EQ(second.dEk, first.dEk);
  // Against another snapshot's mean, the fluctuations are larger.
  measure::VelocityProfile other;
  System faster = s;
  for (int i = 0; i < faster.grains(); ++i) faster.bodies.vx[i] += 1;
  sampler.measure(faster, walls, p, &other);
  EXPECT_GT(sampler.measure(s, walls, p, &other).dEk, first.dEk);
}

TEST(Sampler, TheSeriesEntryKeepsTheSamplesSummaryAndTheWallSpeed) {
  SampleMeasures m;
  m.mu = 0.3;
  m.mu_bulk = 0.28;
  m.phi = 0.8;
  m.counts.Z = 3.1;
  m.H = 20;
  m.dEk = 1e-3;
  m.Ep = 2e-3;
  m.I = 0.01;
  const Sample sample = shear_sample(m, 2.5, 0.21);
  const Sample expected{2.5, 0.3, 0.28, 0.8, 3.1, 20, 1e-3, 2e-3, 0.01, 0.21};
  for (const schema::SampleField& field : schema::sample_fields())
    EXPECT_EQ(sample.*field.member, expected.*field.member) << field.key;
}

TEST(Sampler, OverlapsAreTalliedInRadiiOfTheSmallerGrain) {
  System s = small_cell();
  CellGrid grid;
  rebuild_pairs(s, grid);
  OverlapTally tally;
  tally_overlaps(s, tally);
  // only grains 0 and 1 touch: δ = 1.0 − 0.9 = 0.1, 0.2 of a radius
  EXPECT_EQ(tally.contacts, 1u);
  EXPECT_NEAR(tally.deepest, 0.2, 1e-12);
  EXPECT_NEAR(tally.sum, 0.2, 1e-12);
  tally_overlaps(s, tally);
  EXPECT_EQ(tally.contacts, 2u);
  EXPECT_NEAR(tally.sum, 0.4, 1e-12);
  EXPECT_NEAR(tally.deepest, 0.2, 1e-12);
}

TEST(Sampler, TheNormalSpringsEnergyIsTheSameFromThePairsAndFromTheSampleStepsContacts) {
  System s = small_cell();
  CellGrid grid;
  rebuild_pairs(s, grid);
  Sampler sampler;
  contact_forces<false>(s, sampler.contact_recorder(s));
  // ½ k_n δ²
  EXPECT_NEAR(normal_spring_energy_of_pairs(s), 0.5 * s.constants.kn * 0.01, 1e-9);
  EXPECT_NEAR(sampler.normal_spring_energy(s), normal_spring_energy_of_pairs(s), 1e-9);
  // A new sample step starts a new contact list.
  s.bodies.x[1] = 3;
  rebuild_pairs(s, grid);
  contact_forces<false>(s, sampler.contact_recorder(s));
  EXPECT_EQ(sampler.normal_spring_energy(s), 0.0);
  EXPECT_EQ(normal_spring_energy_of_pairs(s), 0.0);
}

// A square lattice of free grains 12 wide and 20 tall (spacing 1 d, no contact), no wall grains.
System lattice_cell() {
  std::vector<testing::GrainSpec> grains;
  for (int row = 0; row < 20; ++row)
    for (int column = 0; column < 12; ++column) grains.push_back({column + 0.5, row + 0.5, 0.4});
  return make_system(grains, {}, 12, 20, {});
}

TEST(Sampler, TheSeedsGammaReadingDividesByTheRecordsMeanRateAndLeavesOursAsItWas) {
  // Three snapshots of affine shear, Γ̇ = a_k at every grain (exact for an affine field), each
  // with a measured bulk rate s_k that is not a_k, the last one sheared backwards.
  const double a[] = {0.02, 0.006, -0.002}, s[] = {0.018, 0.004, -0.001};
  const double bulk_margin = 5;
  System cell = lattice_cell();
  Sampler seeds, plain;
  measure::GammaAccumulator ours, ours_before, unused[4];
  measure::AbsoluteGammaSums mean_rate, untouched;
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < cell.grains(); ++i) cell.bodies.vx[i] = a[k] * cell.bodies.y[i];
    seeds.measure_local_shear_rates(cell, bulk_margin, s[k], {ours, unused[0], unused[1], mean_rate},
                                    {false, true});
    // The engine before the seed's reading: no call for a snapshot sheared backwards.
    if (s[k] > 0)
      plain.measure_local_shear_rates(cell, bulk_margin, s[k], {ours_before, unused[2], unused[3], untouched},
                                      {false, false});
  }
  // Bulk grains: rows with centres in [5, 15], 10 rows of 12.
  const double bulk = 120;
  EXPECT_EQ(mean_rate.values, 3 * bulk);
  EXPECT_EQ(mean_rate.snapshots, 3.0);
  // δΓ̇/⟨γ̇⟩ = sqrt(⟨a²⟩ − ⟨a⟩²) / ⟨s⟩, every grain of a snapshot at a_k
  const double mean = (a[0] + a[1] + a[2]) / 3, squares = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) / 3;
  const double expected = std::sqrt(squares - mean * mean) / ((s[0] + s[1] + s[2]) / 3);
  EXPECT_NEAR(measure::spread_over_mean_rate(mean_rate), expected, 1e-9 * expected);
  // Ours: Γ̇/s_k of the two forward snapshots, {a_0/s_0, a_1/s_1} over as many grains each.
  const double r0 = a[0] / s[0], r1 = a[1] / s[1];
  EXPECT_EQ(ours.samples, 2 * bulk);
  EXPECT_NEAR(measure::relative_spread(ours), 0.5 * std::abs(r0 - r1), 1e-9);
  // and bit for bit what it was without the seed's reading.
  EXPECT_EQ(ours.counts, ours_before.counts);
  EXPECT_EQ(ours.below, ours_before.below);
  EXPECT_EQ(ours.above, ours_before.above);
  EXPECT_EQ(ours.samples, ours_before.samples);
  EXPECT_EQ(ours.sum, ours_before.sum);
  EXPECT_EQ(ours.sum_squares, ours_before.sum_squares);
  EXPECT_EQ(untouched.values, 0.0);
  EXPECT_EQ(unused[0].samples, 0.0);
}

TEST(Sampler, AnAffineDisplacementGivesGammaEqualToTheShearRateAtEveryGrain) {
  // Every grain displaced by Δx = γ̇ y Δt since the previous sample: u = Δx/Δt is affine, so
  // Γ̇ = γ̇ exactly at every grain and the bulk rate of those velocities is γ̇: Γ̇/γ̇ = 1, no spread,
  // whatever the instantaneous velocities (here noise of ±1, which the reading never sees).
  const double gamma_dot = 0.004, elapsed = 25, bulk_margin = 5;
  System cell = lattice_cell();
  cell.bodies.x_travel.resize(static_cast<std::size_t>(cell.grains()));
  for (int i = 0; i < cell.grains(); ++i) {
    cell.bodies.x_travel[i] = gamma_dot * cell.bodies.y[i] * elapsed;
    cell.bodies.vx[i] = i % 2 ? 1.0 : -1.0;
  }
  Sampler sampler;
  measure::GammaAccumulator displacement;
  measure::AbsoluteGammaSums mean_rate;
  sampler.measure_displacement_shear_rates(cell, bulk_margin, elapsed, {displacement, mean_rate});
  EXPECT_EQ(displacement.samples, 120.0);  // the bulk grains: 10 rows of 12
  EXPECT_NEAR(measure::relative_mean(displacement), 1.0, 1e-9);
  EXPECT_NEAR(measure::relative_spread(displacement), 0.0, 1e-6);
  EXPECT_EQ(mean_rate.values, 120.0);
  EXPECT_NEAR(mean_rate.sum / mean_rate.values, gamma_dot, 1e-12);
  EXPECT_NEAR(mean_rate.rate_sum, gamma_dot, 1e-12);
  EXPECT_NEAR(measure::spread_over_mean_rate(mean_rate), 0.0, 1e-6);
  // No time elapsed or no displacements kept: nothing accumulated.
  sampler.measure_displacement_shear_rates(cell, bulk_margin, 0.0, {displacement, mean_rate});
  const std::vector<double> kept = cell.bodies.x_travel;
  cell.bodies.x_travel.clear();
  sampler.measure_displacement_shear_rates(cell, bulk_margin, elapsed, {displacement, mean_rate});
  EXPECT_EQ(displacement.samples, 120.0);
  EXPECT_EQ(mean_rate.snapshots, 1.0);
  // A bulk sheared backwards: into the absolute sums (every sample in), not the per-sample ratio.
  cell.bodies.x_travel = kept;
  for (double& travel : cell.bodies.x_travel) travel = -travel;
  sampler.measure_displacement_shear_rates(cell, bulk_margin, elapsed, {displacement, mean_rate});
  EXPECT_EQ(displacement.samples, 120.0);
  EXPECT_EQ(mean_rate.values, 240.0);
  EXPECT_NEAR(mean_rate.rate_sum, 0.0, 1e-12);
}

// The lattice under affine shear u = γ̇ y (its measured bulk rate is γ̇), every grain spinning at
// ω, sampled with rotational_energy as asked.
SampleMeasures spinning_lattice_sample(double gamma_dot, double omega, bool rotational_energy) {
  System cell = lattice_cell();
  cell.constants.pressure = 1;
  cell.top.vx = gamma_dot * 20;
  for (int i = 0; i < cell.grains(); ++i) {
    cell.bodies.vx[i] = gamma_dot * cell.bodies.y[i];
    cell.bodies.omega[i] = omega;
  }
  CellGrid grid;
  testing::prime<false>(cell, grid);
  RunParameters p;
  p.system.bulk_margin = 5;
  p.measure.rotational_energy = rotational_energy;
  return Sampler().measure(cell, WallForceSums{0, 0, 0, 0, 1}, p, nullptr);
}

TEST(Sampler, TheRotationalEnergyIsEachGrainsSpinAboutTheMeanFlowsRotation) {
  // 240 grains of radius 0.4 (m = 4 r² = 0.64, J = ½ m r² = 0.0512); ω̄ = −γ̇/2 = −0.005.
  const double gamma_dot = 0.01, J = 0.5 * 0.64 * 0.4 * 0.4;
  const SampleMeasures spinning = spinning_lattice_sample(gamma_dot, 0.003, true);
  EXPECT_NEAR(spinning.I, gamma_dot, 1e-14);
  // ½ J (ω − ω̄)² = ½ J (0.003 + 0.005)², the same for every grain
  EXPECT_NEAR(spinning.dEk_rot, 0.5 * J * 0.008 * 0.008, 1e-18);
  // Turning with the flow (ω = ω̄): no fluctuation.
  EXPECT_NEAR(spinning_lattice_sample(gamma_dot, -0.005, true).dEk_rot, 0.0, 1e-20);
  // A frictionless flow: no torque acts, ω stays 0, and each grain counts ½ J (γ̇/2)².
  EXPECT_NEAR(spinning_lattice_sample(gamma_dot, 0.0, true).dEk_rot, 0.5 * J * 0.005 * 0.005,
              1e-18);
  // Not asked for: NaN, and the translational δE_k (0 for the affine field) as it was.
  const SampleMeasures plain = spinning_lattice_sample(gamma_dot, 0.003, false);
  EXPECT_TRUE(std::isnan(plain.dEk_rot));
  EXPECT_EQ(plain.dEk, spinning.dEk);
  EXPECT_NEAR(plain.dEk, 0.0, 1e-18);
}

TEST(Sampler, MomentumIsThatOfTheFreeGrainsAlongX) {
  const System s = small_cell();
  // P_x = Σ m v_x with m = d²: 1·0.3 + 1·(−0.1) + 1·0.2 + 0.64·0.5
  EXPECT_NEAR(momentum_x(s), 0.3 - 0.1 + 0.2 + 0.64 * 0.5, 1e-12);
}

}  // namespace
}  // namespace granular::engine::run
