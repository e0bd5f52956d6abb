// Results: written once, read back bit for bit; the series stays bounded.
#include "engine/identity.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::all_bits;
using testing::point;
using testing::StoreTest;

class Results : public StoreTest {
 protected:
  LeaseRef start_one(Store& store, const engine::RunParameters& parameters) {
    store.create_campaign("c", "{}", std::vector{parameters});
    auto claimed = store.claim_next_run({"w", {}, {}});
    EXPECT_TRUE(claimed);
    return claimed->lease;
  }
};

TEST_F(Results, RunResultsRoundTripBitExact) {
  Store store = open();
  const auto lease = start_one(store, point(1000, 0.01, 0.4));
  const auto written = testing::distinct_results(42);
  ASSERT_EQ(store.finish_run(lease, written), WriteOutcome::stored);

  const auto read = store.load_results(lease.run_id);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->status, written.status);
  EXPECT_EQ(read->message, written.message);
  EXPECT_EQ(all_bits(*read), all_bits(written));

  // Through a reader's connection too, and the statistics in the run listing.
  const auto reader = Store::open_read_only(path_);
  EXPECT_EQ(all_bits(*reader.load_results(lease.run_id)), all_bits(written));
  auto listed = *reader.find_run(lease.run_id)->statistics;
  auto expected = written;
  expected.series.clear();
  expected.gamma_pdf = {};
  EXPECT_EQ(all_bits(listed), all_bits(expected));
  EXPECT_EQ(reader.find_run(lease.run_id)->state, RunState::converged);
}

TEST_F(Results, CpuSecondsAddUpOverCheckpointsAndClaimsAndADuplicateAddsNothing) {
  Store store = open();
  const auto parameters = point(1000, 0.01, 0.4);
  auto lease = start_one(store, parameters);
  EXPECT_FALSE(store.find_run(lease.run_id)->cpu_seconds);  // not measured yet
  const std::vector<std::byte> state(4);
  ASSERT_EQ(store.save_checkpoint(lease, 1.0, state, 2.5), WriteOutcome::stored);
  ASSERT_EQ(store.save_checkpoint(lease, 1.0, state, 7.0), WriteOutcome::duplicate);
  EXPECT_EQ(store.find_run(lease.run_id)->cpu_seconds, 2.5);
  // Resumed by another claim: its seconds add to the first's.
  ASSERT_EQ(store.release_run(lease), WriteOutcome::stored);
  lease = store.claim_next_run({"w", {}, {}})->lease;
  ASSERT_EQ(store.save_checkpoint(lease, 2.0, state, 0.0),
            WriteOutcome::stored);  // 0: not measured
  ASSERT_EQ(store.finish_run(lease, testing::distinct_results(3), {}, 1.25), WriteOutcome::stored);
  ASSERT_EQ(store.finish_run(lease, testing::distinct_results(3), {}, 1.25),
            WriteOutcome::duplicate);
  EXPECT_EQ(store.find_run(lease.run_id)->cpu_seconds, 3.75);
  const auto campaign = store.find_campaign("c");
  EXPECT_EQ(campaign->cpu_seconds, 3.75);
  EXPECT_EQ(campaign->cpu_measured_runs, 1);
}

TEST_F(Results, UnmeasuredStatisticsStayNaNAndEmptyHistogramStaysEmpty) {
  Store store = open();
  const auto lease = start_one(store, point(100, 0.1, 0));
  engine::RunResults unstable;  // defaults: NaN everywhere
  unstable.status = engine::RunStatus::unstable;
  unstable.message = "overlap 0.31 of the smaller radius at strain 0.4: lower --dt-fraction";
  ASSERT_EQ(store.finish_run(lease, unstable), WriteOutcome::stored);
  const auto read = store.load_results(lease.run_id);
  EXPECT_EQ(all_bits(*read), all_bits(unstable));
  EXPECT_TRUE(read->gamma_pdf.edges.empty());
  const auto run = store.find_run(lease.run_id);
  EXPECT_EQ(run->state, RunState::unstable);
  EXPECT_EQ(run->message, unstable.message);
}

TEST_F(Results, FinishedSeriesIsDecimatedToTheBound) {
  Store store = open();
  const auto lease = start_one(store, point(1000, 0.01, 0.4));
  auto results = testing::distinct_results(3, 5000);
  ASSERT_EQ(store.finish_run(lease, results), WriteOutcome::stored);
  const auto series = store.load_series(lease.run_id);
  // 5000 samples: stride 4 keeps indices 0, 4, ..., 4996 (1250 samples); stride 2 would keep 2500.
  ASSERT_EQ(series.size(), 1250u);
  for (std::size_t k = 0; k < series.size(); ++k)
    ASSERT_EQ(testing::bits(series[k].mu), testing::bits(results.series[4 * k].mu)) << k;
}

TEST_F(Results, LiveSeriesStaysBoundedAndMatchesTheFinalOne) {
  Store store = open();
  const auto lease = start_one(store, point(1000, 0.01, 0.4));
  const auto results = testing::distinct_results(9, 4321);
  std::size_t max_seen = 0;
  for (std::size_t first = 0; first < results.series.size(); first += 100) {
    const auto count = std::min<std::size_t>(100, results.series.size() - first);
    const auto batch = std::span(results.series).subspan(first, count);
    ASSERT_EQ(store.append_series(lease, first, batch), WriteOutcome::stored);
    // The same batch again (a retried upload) changes nothing.
    EXPECT_EQ(store.append_series(lease, first, batch), WriteOutcome::duplicate);
    max_seen = std::max(max_seen, store.load_series(lease.run_id).size());
  }
  EXPECT_LE(max_seen, static_cast<std::size_t>(kMaxSeriesSamples));
  const auto live = store.load_series(lease.run_id);
  EXPECT_GT(live.size(), static_cast<std::size_t>(kMaxSeriesSamples) / 2);
  ASSERT_EQ(store.finish_run(lease, results), WriteOutcome::stored);
  const auto final_series = store.load_series(lease.run_id);
  ASSERT_EQ(final_series.size(), live.size());
  for (std::size_t k = 0; k < live.size(); ++k)
    ASSERT_EQ(testing::bits(live[k].strain), testing::bits(final_series[k].strain)) << k;
}

}  // namespace
}  // namespace granular::store
