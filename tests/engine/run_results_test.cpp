// The results of a run from its record (engine/run/results.hpp): every statistic over the
// steady part alone, the counts some samples lack left out, the walls' balance, δE_g from δH, the
// ledger's balance and the overlaps; the transient's crossings of the validity bound noted.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "engine/run/results.hpp"
#include "engine/schema/statistic_fields.hpp"

namespace granular::engine::run {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// n samples: every series 1 over the first `early` samples and 2 after (the walls 2.5 and 1.5).
Record two_level_record(std::size_t n, std::size_t early) {
  Record record;
  record.begin(0);
  for (std::size_t k = 0; k < n; ++k) {
    const double v = k < early ? 1.0 : 2.0;
    SampleMeasures m;
    m.mu = m.mu_bulk = m.phi = m.I = m.I_lower = m.I_upper = v;
    m.counts.Z = m.counts.Z_nr = m.counts.zeta = m.counts.non_rattler_fraction = v;
    m.dZ = m.dEk = m.Ep = m.H = v;
    m.bulk.Z = m.bulk.dZ = m.backbone.Z = m.backbone.dZ = m.backbone.fraction = v;
    m.slip.bottom = m.slip.top = 0.1 * v;
    m.mu_top = v + 0.5;
    m.mu_bot = v - 0.5;
    record.append(m, 0.01 * static_cast<double>(k + 1));
    record.momentum.push_back(0);
  }
  return record;
}

Constants constants_of(double pressure, double width, int grains) {
  Constants c;
  c.pressure = pressure;
  c.width = width;
  c.grains = grains;
  return c;
}

TEST(RunResults, EveryStatisticIsThatOfTheSteadyPart) {
  Record record = two_level_record(100, 40);
  record.steady_first = 40;
  const RunResults r = steady_statistics(record, RecordLedger{}, constants_of(1, 10, 50), false);
  for (const Estimate* e : {&r.mu, &r.mu_bulk, &r.phi, &r.I, &r.Z, &r.Z_nr, &r.zeta, &r.dZ, &r.dEk, &r.Ep, &r.H,
                            &r.non_rattler_fraction, &r.Z_bulk, &r.dZ_bulk, &r.Z_backbone, &r.dZ_backbone,
                            &r.backbone_fraction, &r.I_lower, &r.I_upper})
    EXPECT_EQ(e->mean, 2.0);
  EXPECT_EQ(r.mu_top.mean, 2.5);
  EXPECT_EQ(r.mu_bot.mean, 1.5);
  // constant over the steady part: no fluctuation
  EXPECT_EQ(r.dH, 0);
  EXPECT_EQ(r.dEp, 0);
  // the walls' momentum balance: μ_top − μ_bot
  EXPECT_EQ(r.wall_imbalance, 1.0);
  EXPECT_NEAR(r.slip_bottom, 0.2, 1e-12);
  EXPECT_NEAR(r.slip, 0.4, 1e-12);
  const RunResults whole = steady_statistics(two_level_record(100, 40), RecordLedger{}, constants_of(1, 10, 50), false);
  EXPECT_DOUBLE_EQ(whole.mu.mean, 1.6);
  EXPECT_GT(whole.dH, 0);
}

TEST(RunResults, EveryStatisticReducedFromTheRecordNamesARecordedColumn) {
  using schema::Reducer;
  const Record record;
  for (const schema::StatisticField& field : schema::statistic_fields()) {
    const bool estimate =
        field.reducer == Reducer::mean_with_block_error || field.reducer == Reducer::finite_mean_with_block_error;
    EXPECT_EQ(field.estimate != nullptr, estimate) << field.key;
    EXPECT_EQ(field.scalar != nullptr, !estimate) << field.key;
    const bool from_record = field.reducer != Reducer::scalar && field.reducer != Reducer::histogram;
    EXPECT_EQ(!field.series.empty(), from_record) << field.key;
    if (from_record) {
      EXPECT_NE(record.find(field.series), nullptr) << field.key << " reduces " << field.series;
    }
  }
}

TEST(RunResults, DEpBlocksIsTheSpreadOfTheOneStrainBlockMeansOfEp) {
  // 5 strain at 0.01 a sample: 5 blocks of 100 samples, E_p = the block's number in block b,
  // plus a fast alternation that the block means average out.
  Record record = two_level_record(500, 0);
  for (std::size_t k = 0; k < 500; ++k)
    record["Ep"][k] = static_cast<double>(k / 100) + (k % 2 == 0 ? 0.5 : -0.5);
  const RunResults r = steady_statistics(record, RecordLedger{}, constants_of(1, 10, 50), false);
  // block means 0, 1, 2, 3, 4: population σ = sqrt(2)
  EXPECT_NEAR(r.dEp_blocks, std::sqrt(2.0), 1e-12);
  // ours, the σ of the samples themselves, holds the alternation too: sqrt(2 + 0.25)
  EXPECT_NEAR(r.dEp, std::sqrt(2.25), 1e-12);
  // Fewer than 3 whole blocks: no number (2.5 strain).
  Record short_record = two_level_record(250, 0);
  EXPECT_TRUE(std::isnan(
      steady_statistics(short_record, RecordLedger{}, constants_of(1, 10, 50), false).dEp_blocks));
  // Only the steady part's blocks count: the first 200 samples cut, blocks 2, 3, 4 remain.
  record.steady_first = 200;
  EXPECT_NEAR(steady_statistics(record, RecordLedger{}, constants_of(1, 10, 50), false).dEp_blocks,
              std::sqrt(2.0 / 3.0), 1e-12);
}

TEST(RunResults, CountsASampleDoesNotHaveAreLeftOut) {
  Record record = two_level_record(6, 0);
  record["Z_nr"] = {3, kNaN, 3, 3, kNaN, 3};
  record["Z_backbone"] = {kNaN, 4, 4, 4, 4, 4};
  record["dZ_backbone"] = {kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  const RunResults r = steady_statistics(record, RecordLedger{}, constants_of(1, 10, 50), false);
  EXPECT_EQ(r.Z_nr.mean, 3);
  EXPECT_EQ(r.Z_backbone.mean, 4);
  EXPECT_TRUE(std::isnan(r.dZ_backbone.mean));
}

TEST(RunResults, TheGapsFluctuationGivesDEgAndTheLedgerTheBalance) {
  Record record = two_level_record(4, 0);
  record["H"] = {19, 21, 19, 21};
  RecordLedger ledger;
  ledger.marks = {{0, 0, 0, 5, 0, 0}, {10, 6, 1, 8, 400, 100}};
  const RunResults r = steady_statistics(record, ledger, constants_of(2, 10, 50), false);
  EXPECT_DOUBLE_EQ(r.dH, 1.0);
  // δE_g = P W δH / N
  EXPECT_DOUBLE_EQ(r.dEg, 2 * 10 * 1.0 / 50);
  EXPECT_DOUBLE_EQ(r.wall_pressure_ratio, 400.0 / 100 / 20);
  EXPECT_DOUBLE_EQ(r.energy_balance_residual, (10.0 + 1 - 6 - 3) / 10);
  const RunResults unbalanced = steady_statistics(record, RecordLedger{}, constants_of(2, 10, 50), false);
  EXPECT_TRUE(std::isnan(unbalanced.wall_pressure_ratio));
  EXPECT_TRUE(std::isnan(unbalanced.energy_balance_residual));
}

TEST(RunResults, OverlapsAndTheGammaHistogramAreOverTheWholeRecord) {
  Record record = two_level_record(10, 5);
  record.steady_first = 5;
  EXPECT_TRUE(std::isnan(steady_statistics(record, RecordLedger{}, constants_of(1, 10, 50), true).overlap_max));
  record.overlaps = {0.3, 1.0, 4};
  measure::accumulate(record.gamma, std::vector<double>{0.5, 1.5, 2.0}, 1.0);
  const RunResults r = steady_statistics(record, RecordLedger{}, constants_of(1, 10, 50), true);
  EXPECT_EQ(r.overlap_max, 0.3);
  EXPECT_EQ(r.overlap_mean, 0.25);
  EXPECT_FALSE(r.gamma_pdf.density.empty());
  EXPECT_FALSE(std::isnan(r.dGamma));
  const RunResults without = steady_statistics(record, RecordLedger{}, constants_of(1, 10, 50), false);
  EXPECT_TRUE(without.gamma_pdf.density.empty());
  EXPECT_TRUE(std::isnan(without.dGamma));
}

TEST(RunResults, AnEmptyRecordHasNoStatistics) {
  const RunResults r = steady_statistics(Record{}, RecordLedger{}, constants_of(1, 10, 50), true);
  EXPECT_TRUE(std::isnan(r.mu.mean));
  EXPECT_TRUE(std::isnan(r.dH));
  EXPECT_TRUE(std::isnan(r.wall_imbalance));
  EXPECT_TRUE(std::isnan(r.slip));
}

TEST(RunResults, TheTransientsCrossingsOfTheValidityBoundAreNotedFromTheFirst) {
  TransientOverlaps overlaps;
  EXPECT_EQ(transient_overlap_note(overlaps, 0.5), "");
  overlaps.count(1.95);
  overlaps.count(2.5);
  EXPECT_EQ(overlaps.steps, 2u);
  EXPECT_EQ(transient_overlap_note(overlaps, 0.5),
            "; the transient (discarded) went past the validity bound overlap_limit 0.5 r on 2 steps from strain 1.95");
}

}  // namespace
}  // namespace granular::engine::run
