// The record (engine/run/record.hpp): one entry per sample in every series, its steady part as
// spans of them, where that part begins and why, and the physical test on that part alone.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string_view>
#include <vector>

#include "engine/run/record.hpp"
#include "record_fixture.hpp"

namespace granular::engine::run {
namespace {

using testing::steady_record;
using testing::with_transient;

SampleMeasures sample_of(double value) {
  SampleMeasures m;
  m.mu = m.mu_top = m.mu_bot = m.mu_bulk = m.phi = m.I = m.I_lower = m.I_upper = value;
  m.counts.Z = m.counts.Z_nr = m.counts.zeta = m.counts.zeta_fraction = m.counts.non_rattler_fraction = value;
  m.dZ = m.dEk = m.Ep = m.H = value;
  m.dZ_zeta_fraction = m.dEp_grains = m.phi_cell = m.phi_overlap_corrected = m.dEk_rot = value;
  m.bulk.dZ_zeta_fraction = value;
  m.bulk.Z = m.bulk.dZ = m.backbone.Z = m.backbone.dZ = m.backbone.fraction = value;
  m.slip.bottom = m.slip.top = value;
  return m;
}

// Where the steady part of this record begins, decided.
Record decided(Record record, const ConvergenceParameters& convergence = {}) {
  decide_steady_start(record, convergence);
  return record;
}

TEST(Record, ASampleGoesIntoEverySeriesButTheMomentumWhichTheRunAddsAfterTheRateHold) {
  Record record;
  record.begin(2.0);
  record.append(sample_of(0.5), 2.01);
  for (std::size_t k = 0; k < kColumnCount; ++k) {
    ASSERT_EQ(record.columns[k].size(), 1u) << kSampleColumns[k].key;
    EXPECT_EQ(record.columns[k][0], 0.5) << kSampleColumns[k].key;
  }
  EXPECT_TRUE(record.momentum.empty());
  EXPECT_EQ(record.recorded_strain[0], 2.01);
  EXPECT_EQ(record.samples(), 1u);
}

TEST(Record, EveryColumnHasItsOwnKeyAndIsFoundByIt) {
  std::set<std::string_view> keys;
  Record record;
  for (std::size_t k = 0; k < kColumnCount; ++k) {
    EXPECT_TRUE(keys.insert(kSampleColumns[k].key).second) << kSampleColumns[k].key;
    EXPECT_EQ(record.find(kSampleColumns[k].key), &record.columns[k]);
  }
  EXPECT_EQ(record.find("momentum"), nullptr);
  EXPECT_EQ(&record["I"], &record.columns[column_index("I")]);
}

TEST(Record, TheStoppingSeriesAreThoseOfTheStoppingStatisticsInTheirOrder) {
  Record record;
  const auto series = record.stopping_series();
  const std::vector<const std::vector<double>*> expected = {&record["mu"], &record["I"], &record["phi"], &record["Z"],
                                                            &record["dZ"], &record["Ep"], &record["dEk"]};
  ASSERT_EQ(series.size(), expected.size());
  for (std::size_t k = 0; k < series.size(); ++k) EXPECT_EQ(series[k], expected[k]) << statistics::kStoppingStatistics[k].name;
}

TEST(Record, TheSteadyPartIsTheSpanFromItsFirstSampleOn) {
  Record record;
  record.begin(0);
  for (int k = 0; k < 5; ++k) record.append(sample_of(k), 0.01 * (k + 1));
  record.steady_first = 3;
  const std::span<const double> part = record.steady(record["mu"]);
  ASSERT_EQ(part.size(), 2u);
  EXPECT_EQ(part[0], 3);
  EXPECT_EQ(part[1], 4);
  EXPECT_DOUBLE_EQ(record.measured_strain(0.01), 0.02);
  // A start past a series' end (the momentum, shorter for a moment) leaves it empty.
  EXPECT_TRUE(record.steady(record.momentum).empty());
  record.steady_first = 10;
  EXPECT_TRUE(record.steady(record["mu"]).empty());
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
  Record short_record = steady_record(15);
  short_record["H"] = with_transient(short_record["H"], 1.0, 5);
  const Record record = decided(short_record);
  EXPECT_EQ(record.steady_first, 0u);
  EXPECT_EQ(record.measuring_start_strain, 1.0);
  EXPECT_EQ(record.steady_note, "measured from strain 1 (every statistic steady from the start of the record at 1)");
}

TEST(Record, WhereTheSteadyPartBeginsIsDecidedAgainAfter25SamplesOr5PercentOfTheRecord) {
  EXPECT_EQ(decided(steady_record(400)).next_truncation_at, 425u);
  EXPECT_EQ(decided(steady_record(1000)).next_truncation_at, 1050u);
}

TEST(Record, TheLastStatisticToSettleDecidesWhereMeasuringStarts) {
  Record settling = steady_record(400);
  settling["H"] = with_transient(settling["H"], 1.0, 20);
  const Record record = decided(settling);
  EXPECT_GT(record.steady_first, 20u);
  EXPECT_LT(record.steady_first, 200u);
  EXPECT_EQ(record.measuring_start_strain, record.recorded_strain[record.steady_first - 1]);
  EXPECT_NE(record.steady_note.find("(H the last to settle)"), std::string::npos) << record.steady_note;
}

TEST(Record, OnlyTheStatisticsTheRunStopsOnDecideAndAlwaysIAndH) {
  Record phi_settles_late = steady_record(400);
  phi_settles_late["phi"] = with_transient(phi_settles_late["phi"], 1.0, 20);
  ConvergenceParameters mu_only;
  mu_only.stopping_statistics = 1;
  const Record without_phi = decided(phi_settles_late, mu_only);
  EXPECT_EQ(without_phi.steady_note.find("phi"), std::string::npos) << without_phi.steady_note;
  const Record with_phi = decided(phi_settles_late);
  EXPECT_GT(with_phi.steady_first, without_phi.steady_first);
  EXPECT_NE(with_phi.steady_note.find("(phi the last to settle)"), std::string::npos) << with_phi.steady_note;

  Record rate_settles_late = steady_record(400);
  rate_settles_late["I"] = with_transient(rate_settles_late["I"], 0.1, 20);
  const Record with_I = decided(rate_settles_late, mu_only);
  EXPECT_GT(with_I.steady_first, without_phi.steady_first);
  EXPECT_NE(with_I.steady_note.find("(I the last to settle)"), std::string::npos) << with_I.steady_note;
}

TEST(Record, TheSteadyPartBeginsNoLaterThanMaxTransientStrain) {
  Record settling = steady_record(400);
  settling["H"] = with_transient(settling["H"], 1.0, 40);
  ConvergenceParameters convergence;
  convergence.max_transient_strain = 1.2;  // the 20th sample
  const Record record = decided(settling, convergence);
  EXPECT_LE(record.steady_first, 20u);
  EXPECT_NE(record.steady_note.find("H settles later: capped at max_transient_strain 1.2)"), std::string::npos)
      << record.steady_note;
}

TEST(Record, ThePhysicalTestJudgesTheSteadyPartAlone) {
  Record record = steady_record(400);
  // The walls carry different stresses over the first 300 samples only.
  for (std::size_t k = 0; k < 300; ++k) record["mu_top"][k] += 1.0;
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
