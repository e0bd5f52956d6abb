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

TEST(Sampler, MomentumIsThatOfTheFreeGrainsAlongX) {
  const System s = small_cell();
  // P_x = Σ m v_x with m = d²: 1·0.3 + 1·(−0.1) + 1·0.2 + 0.64·0.5
  EXPECT_NEAR(momentum_x(s), 0.3 - 0.1 + 0.2 + 0.64 * 0.5, 1e-12);
}

}  // namespace
}  // namespace granular::engine::run
