// The analysis read: a campaign's runs with statistics and all Γ̇ histograms in one snapshot,
// without the series, and the change counters that key the caches built on it.
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::all_bits;
using testing::point;
using testing::StoreTest;

class AnalysisReads : public StoreTest {
 protected:
  // Finishes the campaign's next ready run with `results`; returns its id.
  std::string finish_next(Store& store, std::int64_t campaign, const engine::RunResults& results) {
    ClaimRequest claim{"w", {}, campaign};
    auto claimed = store.claim_next_run(claim);
    EXPECT_TRUE(claimed);
    EXPECT_EQ(store.finish_run(claimed->lease, results), WriteOutcome::stored);
    return claimed->lease.run_id;
  }
};

TEST_F(AnalysisReads, GiveTheSameStatisticsAndHistogramsAsTheFullResultsWithoutTheSeries) {
  Store store = open();
  std::vector<engine::RunParameters> runs = {point(100, 0.01, 0), point(100, 0.1, 0), point(1000, 0.01, 0.4),
                                             point(1000, 0.1, 0.4)};
  const auto id = store.create_campaign("c", "{}", runs).id;
  // Another campaign's histograms must not leak into this one's.
  const auto other = store.create_campaign("other", "{}", std::vector{point(10, 0.05, 0)}).id;
  finish_next(store, other, testing::distinct_results(99));
  // Three finished (one without a histogram), one still pending.
  finish_next(store, id, testing::distinct_results(1, 300));
  finish_next(store, id, testing::distinct_results(2, 50));
  engine::RunResults no_histogram = testing::distinct_results(3);
  no_histogram.gamma_pdf = {};
  const std::string without = finish_next(store, id, no_histogram);

  const Store reader = Store::open_read_only(path_);
  const CampaignAnalysisInputs inputs = reader.analysis_inputs_of_campaign(id);
  const auto listed = reader.runs_of_campaign(id);
  ASSERT_EQ(inputs.runs.size(), listed.size());
  EXPECT_EQ(inputs.results_revision, reader.find_campaign(id)->results_revision);
  int with_statistics = 0;
  for (std::size_t k = 0; k < listed.size(); ++k) {
    const RunRecord& run = inputs.runs[k];
    EXPECT_EQ(run.run_id, listed[k].run_id);
    EXPECT_EQ(run.state, listed[k].state);
    ASSERT_EQ(run.statistics.has_value(), listed[k].statistics.has_value());
    if (!run.statistics) {
      EXPECT_EQ(inputs.gamma_pdfs.count(run.run_id), 0u);
      continue;
    }
    ++with_statistics;
    // What load_results gives, series aside: the statistics and the histogram, bit for bit.
    engine::RunResults full = *reader.load_results(run.run_id);
    EXPECT_FALSE(full.series.empty());
    full.series.clear();
    engine::RunResults read = *run.statistics;
    EXPECT_TRUE(read.series.empty());
    auto histogram = inputs.gamma_pdfs.find(run.run_id);
    if (run.run_id == without) {
      EXPECT_EQ(histogram, inputs.gamma_pdfs.end());
    } else {
      ASSERT_NE(histogram, inputs.gamma_pdfs.end());
      read.gamma_pdf = histogram->second;
    }
    EXPECT_EQ(all_bits(read), all_bits(full)) << run.run_id;
  }
  EXPECT_EQ(with_statistics, 3);
  EXPECT_EQ(inputs.gamma_pdfs.size(), 2u);
  EXPECT_EQ(reader.gamma_pdfs_of_campaign(id).size(), 2u);
  EXPECT_THROW(reader.analysis_inputs_of_campaign(id + 100), NotFoundError);
}

TEST_F(AnalysisReads, RevisionsMoveOnlyWithWhatTheyCover) {
  Store store = open();
  const auto id = store.create_campaign("c", "{}", std::vector{point(100, 0.01, 0), point(100, 0.1, 0)}).id;
  const auto bystander = store.create_campaign("b", "{}", std::vector{point(10, 0.05, 0)}).id;
  const auto at = [&](std::int64_t campaign) {
    auto c = store.find_campaign(campaign);
    // The cheap look-up (by name or id) agrees with the full one.
    for (const std::string& key : {c->name, std::to_string(campaign)}) {
      auto cheap = store.find_campaign_revisions(key);
      EXPECT_TRUE(cheap && cheap->id == campaign && cheap->revision == c->revision &&
                  cheap->results_revision == c->results_revision) << key;
    }
    return std::pair{c->revision, c->results_revision};
  };
  const auto created = at(id);
  const auto bystander_before = at(bystander);
  EXPECT_EQ(at(id), created) << "reading changes nothing";

  // A claim (state pending -> running) changes both; a checkpoint only what the page shows.
  auto claimed = store.claim_next_run({"w", {}, id});
  ASSERT_TRUE(claimed);
  const auto running = at(id);
  EXPECT_GT(running.first, created.first);
  EXPECT_GT(running.second, created.second);
  const std::vector<std::byte> blob(16, std::byte{7});
  ASSERT_EQ(store.save_checkpoint(claimed->lease, 1.5, blob), WriteOutcome::stored);
  const auto checkpointed = at(id);
  EXPECT_GT(checkpointed.first, running.first);
  EXPECT_EQ(checkpointed.second, running.second);

  // A result changes both; the other campaign is untouched throughout.
  ASSERT_EQ(store.finish_run(claimed->lease, testing::distinct_results(5)), WriteOutcome::stored);
  const auto finished = at(id);
  EXPECT_GT(finished.first, checkpointed.first);
  EXPECT_GT(finished.second, checkpointed.second);
  EXPECT_EQ(at(bystander), bystander_before);

  // Cancelling (campaign and pending run states) moves both.
  store.cancel_campaign(id);
  EXPECT_GT(at(id).first, finished.first);
  EXPECT_GT(at(id).second, finished.second);
  EXPECT_FALSE(store.find_campaign_revisions("nope"));
  EXPECT_FALSE(store.find_campaign_revisions("999"));
}

}  // namespace
}  // namespace granular::store
