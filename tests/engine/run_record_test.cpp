// The record (engine/run/record.hpp): one entry per sample in every series, its steady part as
// spans of them, where that part begins and why, and the physical test on that part alone.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "engine/run/record.hpp"
#include "synthetic_series.hpp"

namespace granular::engine::run {
namespace {

using testing::ar1_series;
using testing::with_transient;

SampleMeasures sample_of(double value) {
  SampleMeasures m;
  m.mu = m.mu_top = m.mu_bot = m.mu_bulk = m.phi = m.I = m.I_lower = m.I_upper = value;
  m.counts.Z = m.counts.Z_nr = m.counts.zeta = m.counts.non_rattler_fraction = value;
  m.dZ = m.dEk = m.Ep = m.H = value;
  m.bulk.Z = m.bulk.dZ = m.backbone.Z = m.backbone.dZ = m.backbone.fraction = value;
  m.slip.bottom = m.slip.top = value;
  return m;
}

// mean + sigma x, x AR(1) noise of unit innovations.
std::vector<double> noisy(double mean, double sigma, std::size_t n, std::uint64_t seed) {
  std::vector<double> x = ar1_series(0.5, n, seed);
  for (double& v : x) v = mean + sigma * v;
  return x;
}

// A steady record of n samples from strain 1 on (sample_strain 0.01): every series AR(1) noise
// about its own mean, the walls agreeing and the grains' momentum bounded.
Record steady_record(std::size_t n) {
  Record record;
  record.begin(1.0);
  for (std::size_t k = 0; k < n; ++k) record.append(sample_of(1.0), 1.0 + 0.01 * static_cast<double>(k + 1));
  record.mu_top = noisy(0.3, 0.01, n, 1);
  record.mu_bot = noisy(0.3, 0.01, n, 2);
  for (std::size_t k = 0; k < n; ++k) record.mu[k] = 0.5 * (record.mu_top[k] + record.mu_bot[k]);
  record.inertial = noisy(0.1, 0.001, n, 3);
  record.phi = noisy(0.8, 0.001, n, 4);
  record.Z = noisy(3.5, 0.01, n, 5);
  record.dZ = noisy(-0.5, 0.01, n, 6);
  record.Ep = noisy(1e-3, 1e-5, n, 7);
  record.dEk = noisy(1e-3, 1e-5, n, 8);
  record.H = noisy(20, 0.01, n, 9);
  record.momentum = noisy(0, 1, n, 10);
  return record;
}

TEST(Record, ASampleGoesIntoEverySeriesButTheMomentumWhichTheRunAddsAfterTheRateHold) {
  Record record;
  record.begin(2.0);
  record.append(sample_of(0.5), 2.01);
  std::set<const std::vector<double>*> distinct;
  for (std::vector<double>* series : record.every_series()) {
    distinct.insert(series);
    EXPECT_EQ(series->size(), series == &record.momentum ? 0u : 1u);
  }
  EXPECT_EQ(distinct.size(), 25u);
  EXPECT_EQ(record.recorded_strain[0], 2.01);
  EXPECT_EQ(record.samples(), 1u);
}

TEST(Record, TheStoppingSeriesAreThoseOfTheStoppingStatisticsInTheirOrder) {
  Record record;
  const auto series = record.stopping_series();
  const std::vector<const std::vector<double>*> expected = {&record.mu, &record.inertial, &record.phi, &record.Z,
                                                            &record.dZ, &record.Ep, &record.dEk};
  ASSERT_EQ(series.size(), expected.size());
  for (std::size_t k = 0; k < series.size(); ++k) EXPECT_EQ(series[k], expected[k]) << statistics::kStoppingStatistics[k].name;
}

TEST(Record, TheSteadyPartIsTheSpanFromItsFirstSampleOn) {
  Record record;
  record.begin(0);
  for (int k = 0; k < 5; ++k) record.append(sample_of(k), 0.01 * (k + 1));
  record.steady_first = 3;
  const std::span<const double> part = record.steady(record.mu);
  ASSERT_EQ(part.size(), 2u);
  EXPECT_EQ(part[0], 3);
  EXPECT_EQ(part[1], 4);
  EXPECT_DOUBLE_EQ(record.measured_strain(0.01), 0.02);
  // A start past a series' end (the momentum, shorter for a moment) leaves it empty.
  EXPECT_TRUE(record.steady(record.momentum).empty());
  record.steady_first = 10;
  EXPECT_TRUE(record.steady(record.mu).empty());
}

TEST(Record, ItBeginsSteadyFromItsStart) {
  Record record;
  record.steady_first = 7;
  record.mean_profile.count = {3};
  record.begin(1.5);
  EXPECT_EQ(record.steady_first, 0u);
  EXPECT_EQ(record.record_start_strain, 1.5);
  EXPECT_EQ(record.measuring_start_strain, 1.5);
  EXPECT_EQ(record.steady_note, "measured from the start of the record");
  EXPECT_TRUE(record.mean_profile.count.empty());
}

TEST(Record, ARecordTooShortToJudgeIsMeasuredFromItsStart) {
  // fewer than 2 statistics::kMinSteadyBatches samples
  Record record = steady_record(15);
  record.H = with_transient(record.H, 1.0, 5);
  ConvergenceParameters convergence;
  decide_steady_start(record, convergence);
  EXPECT_EQ(record.steady_first, 0u);
  EXPECT_EQ(record.measuring_start_strain, 1.0);
  EXPECT_EQ(record.steady_note, "measured from strain 1 (every statistic steady from the start of the record at 1)");
}

TEST(Record, WhereTheSteadyPartBeginsIsDecidedAgainAfter25SamplesOr5PercentOfTheRecord) {
  ConvergenceParameters convergence;
  Record record = steady_record(400);
  decide_steady_start(record, convergence);
  EXPECT_EQ(record.next_truncation_at, 425u);
  Record longer = steady_record(1000);
  decide_steady_start(longer, convergence);
  EXPECT_EQ(longer.next_truncation_at, 1050u);
}

TEST(Record, TheLastStatisticToSettleDecidesWhereMeasuringStarts) {
  Record record = steady_record(400);
  record.H = with_transient(record.H, 1.0, 20);
  ConvergenceParameters convergence;
  decide_steady_start(record, convergence);
  EXPECT_GT(record.steady_first, 20u);
  EXPECT_LT(record.steady_first, 200u);
  EXPECT_EQ(record.measuring_start_strain, record.recorded_strain[record.steady_first - 1]);
  EXPECT_NE(record.steady_note.find("(H the last to settle)"), std::string::npos) << record.steady_note;
}

TEST(Record, OnlyTheStatisticsTheRunStopsOnDecideAndAlwaysIAndH) {
  Record phi_settles_late = steady_record(400);
  phi_settles_late.phi = with_transient(phi_settles_late.phi, 1.0, 20);
  ConvergenceParameters mu_only;
  mu_only.stopping_statistics = 1;
  decide_steady_start(phi_settles_late, mu_only);
  const std::uint64_t without_phi = phi_settles_late.steady_first;
  EXPECT_EQ(phi_settles_late.steady_note.find("phi"), std::string::npos) << phi_settles_late.steady_note;
  ConvergenceParameters all;
  decide_steady_start(phi_settles_late, all);
  EXPECT_GT(phi_settles_late.steady_first, without_phi);
  EXPECT_NE(phi_settles_late.steady_note.find("(phi the last to settle)"), std::string::npos)
      << phi_settles_late.steady_note;

  Record rate_settles_late = steady_record(400);
  rate_settles_late.inertial = with_transient(rate_settles_late.inertial, 0.1, 20);
  decide_steady_start(rate_settles_late, mu_only);
  EXPECT_GT(rate_settles_late.steady_first, without_phi);
  EXPECT_NE(rate_settles_late.steady_note.find("(I the last to settle)"), std::string::npos);
}

TEST(Record, TheSteadyPartBeginsNoLaterThanMaxTransientStrain) {
  Record record = steady_record(400);
  record.H = with_transient(record.H, 1.0, 40);
  ConvergenceParameters convergence;
  convergence.max_transient_strain = 1.2;  // the 20th sample
  decide_steady_start(record, convergence);
  EXPECT_LE(record.steady_first, 20u);
  EXPECT_NE(record.steady_note.find("H settles later: capped at max_transient_strain 1.2)"), std::string::npos)
      << record.steady_note;
}

TEST(Record, ThePhysicalTestJudgesTheSteadyPartAlone) {
  Record record = steady_record(400);
  // The walls carry different stresses over the first 300 samples only.
  for (std::size_t k = 0; k < 300; ++k) record.mu_top[k] += 1.0;
  RunParameters p;
  p.point.inertial_number = 0.1;
  p.measure.sample_strain = 0.01;
  const statistics::SteadyVerdict whole = steady_verdict(record, p, 100);
  EXPECT_FALSE(whole.steady);
  EXPECT_NE(whole.reason.find("walls disagree"), std::string::npos) << whole.reason;
  record.steady_first = 300;
  const statistics::SteadyVerdict part = steady_verdict(record, p, 100);
  EXPECT_TRUE(part.steady) << part.reason;
}

}  // namespace
}  // namespace granular::engine::run
