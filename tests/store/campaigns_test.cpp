// Campaigns: identity and dedup of runs, resume, conflicts, progress, cancel, extend, retry.
#include "engine/identity.hpp"
#include "store/sqlite.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::point;
using testing::StoreTest;

class Campaigns : public StoreTest {
 protected:
  // Claims and finishes one ready run of `campaign` with the given engine status.
  std::string finish_next(Store& store, engine::RunStatus status, std::int64_t campaign) {
    auto claimed = store.claim_next_run({"w", {}, campaign});
    EXPECT_TRUE(claimed);
    auto results = testing::distinct_results(7);
    results.status = status;
    results.strain = claimed->parameters.convergence.max_strain;
    EXPECT_EQ(store.finish_run(claimed->lease, results), WriteOutcome::stored);
    return claimed->lease.run_id;
  }
};

std::vector<engine::RunParameters> grid(std::vector<double> S, std::vector<double> I,
                                        double mu_p, double max_strain = 20) {
  std::vector<engine::RunParameters> runs;
  for (double s : S)
    for (double i : I) runs.push_back(point(s, i, mu_p, max_strain));
  return runs;
}

TEST_F(Campaigns, RunIdentityIgnoresMaxStrainButNothingPhysical) {
  const auto base = point(1000, 0.01, 0.4, 20);
  EXPECT_EQ(engine::run_identity(base), engine::run_identity(point(1000, 0.01, 0.4, 50)));
  auto other_seed = base;
  other_seed.system.seed = 2;
  auto other_dt = base;
  other_dt.system.dt_fraction = 0.01;
  auto other_tolerance = base;
  other_tolerance.convergence.rel_tol = 0.02;
  for (const auto& other : {other_seed, other_dt, other_tolerance, point(1000, 0.01, 0.5)})
    EXPECT_NE(engine::run_identity(base), engine::run_identity(other));
  auto negative_zero = point(1000, 0.01, -0.0);
  EXPECT_EQ(engine::run_identity(negative_zero), engine::run_identity(point(1000, 0.01, 0.0)));
  EXPECT_EQ(engine::run_identity(base).size(), 16u);
}

TEST_F(Campaigns, SharedRunsAreStoredOnceAndSimulatedOnce) {
  Store store = open();
  const auto a = store.create_campaign("a", "{a}", grid({100, 1000}, {0.01, 0.1}, 0));
  EXPECT_EQ(a.runs, 4);
  EXPECT_EQ(a.new_runs, 4);
  // b shares S = 1000 with a, and lists one point twice.
  auto b_runs = grid({1000, 10000}, {0.01, 0.1}, 0);
  b_runs.push_back(b_runs.front());
  const auto b = store.create_campaign("b", "{b}", b_runs);
  EXPECT_EQ(b.runs, 4);
  EXPECT_EQ(b.new_runs, 2);
  EXPECT_NE(a.id, b.id);

  // Finish everything through a's queue, then b's: the shared runs are not handed out again.
  int claims = 0;
  while (auto claimed = store.claim_next_run({"w", {}, {}})) {
    auto results = testing::distinct_results(claims);
    ASSERT_EQ(store.finish_run(claimed->lease, results), WriteOutcome::stored);
    ++claims;
  }
  EXPECT_EQ(claims, 6);
  EXPECT_EQ(store.find_campaign(a.id)->progress.converged, 4);
  EXPECT_EQ(store.find_campaign(b.id)->progress.converged, 4);
  EXPECT_EQ(store.find_campaign(b.id)->status, CampaignStatus::done);
  const auto shared = engine::run_identity(point(1000, 0.1, 0));
  EXPECT_EQ(store.campaigns_of_run(shared), (std::vector<std::int64_t>{a.id, b.id}));
}

TEST_F(Campaigns, SameNameSameDefinitionResumesDifferentDefinitionConflicts) {
  Store store = open();
  const auto runs = grid({100}, {0.01, 0.1}, 0.4);
  const auto first = store.create_campaign("demo", "{\"grid\":1}", runs);
  EXPECT_FALSE(first.resumed);
  const auto again = store.create_campaign("demo", "{\"grid\":1}", runs);
  EXPECT_TRUE(again.resumed);
  EXPECT_EQ(again.id, first.id);
  EXPECT_EQ(again.runs, 2);
  EXPECT_EQ(again.new_runs, 0);
  try {
    store.create_campaign("demo", "{\"grid\":2}", runs);
    FAIL() << "a different definition under the same name was accepted";
  } catch (const ConflictError& error) {
    EXPECT_NE(std::string(error.what()).find("'demo'"), std::string::npos) << error.what();
  }
  EXPECT_EQ(store.list_campaigns().size(), 1u);
  // Asked to replace it (the caller's policy allowed the change): resumed, the definition taken
  // and both change counters grown, in the same transaction.
  const auto before = *store.find_campaign(first.id);
  const auto replaced =
      store.create_campaign("demo", "{\"grid\":3}", runs, 0, {}, Store::OtherDefinition::replace);
  EXPECT_TRUE(replaced.resumed);
  EXPECT_EQ(replaced.id, first.id);
  const auto after = *store.find_campaign(first.id);
  EXPECT_EQ(after.definition, "{\"grid\":3}");
  EXPECT_GT(after.revision, before.revision);
  EXPECT_GT(after.results_revision, before.results_revision);
}

TEST_F(Campaigns, ResumingRunsOfAnotherEngineVersionIsRefused) {
  const auto runs = grid({100}, {0.01}, 0.4);
  {
    Store store = open();
    store.create_campaign("old", "{}", runs);
  }
  {
    // As if an older build had written the run.
    sqlite::Database raw(path_, sqlite::Database::Mode::read_write_create,
                         std::chrono::milliseconds(1000));
    raw.exec("UPDATE runs SET engine_version = 'granular-engine-0'");
  }
  Store store = open();
  try {
    store.create_campaign("old", "{}", runs);
    FAIL() << "resumed over runs of another engine";
  } catch (const ConflictError& error) {
    EXPECT_NE(std::string(error.what()).find("granular-engine-0"), std::string::npos)
        << error.what();
  }
  EXPECT_EQ(store.create_campaign("new", "{}", runs).runs, 1);
}

TEST_F(Campaigns, FindByIdOrNameAndListWithProgress) {
  Store store = open();
  const auto a = store.create_campaign("frictionless", "{}", grid({100, 1000}, {0.01, 0.1}, 0));
  const auto b = store.create_campaign("17", "{}", grid({100}, {0.001}, 0.4));
  EXPECT_EQ(store.find_campaign("frictionless")->id, a.id);
  EXPECT_EQ(store.find_campaign(std::to_string(a.id))->name, "frictionless");
  EXPECT_EQ(store.find_campaign("17")->id, b.id);  // a name wins over an id
  EXPECT_FALSE(store.find_campaign("nope"));
  EXPECT_FALSE(store.find_campaign(std::int64_t{999}));

  finish_next(store, engine::RunStatus::converged, a.id);
  finish_next(store, engine::RunStatus::unconverged, a.id);
  finish_next(store, engine::RunStatus::unstable, a.id);
  ASSERT_TRUE(store.claim_next_run({"w", {}, a.id}));
  const auto list = store.list_campaigns();
  ASSERT_EQ(list.size(), 2u);
  const auto& p = list[0].progress;
  EXPECT_EQ(list[0].name, "frictionless");
  EXPECT_EQ(p.total, 4);
  EXPECT_EQ(p.pending, 0);
  EXPECT_EQ(p.running, 1);
  EXPECT_EQ(p.converged, 1);
  EXPECT_EQ(p.unconverged, 1);
  EXPECT_EQ(p.failed, 1);
  EXPECT_EQ(list[1].progress.pending, 1);

  const auto runs = store.runs_of_campaign(a.id);
  ASSERT_EQ(runs.size(), 4u);
  for (std::size_t k = 1; k < runs.size(); ++k)  // ordered by (S, I)
    EXPECT_LE(runs[k - 1].parameters.point.stiffness, runs[k].parameters.point.stiffness);
  int with_statistics = 0;
  for (const auto& run : runs) with_statistics += run.statistics.has_value();
  EXPECT_EQ(with_statistics, 3);
}

TEST_F(Campaigns, CancelKeepsRunsAnotherActiveCampaignWants) {
  Store store = open();
  const auto a = store.create_campaign("a", "{}", grid({100, 1000}, {0.01}, 0));
  const auto b = store.create_campaign("b", "{}", grid({1000}, {0.01}, 0));
  EXPECT_EQ(store.cancel_campaign(a.id), 1);  // S = 100 only; S = 1000 is b's too
  EXPECT_EQ(store.find_campaign(a.id)->status, CampaignStatus::cancelled);
  EXPECT_EQ(store.find_campaign(a.id)->progress.cancelled, 1);
  EXPECT_FALSE(store.run_wanted(engine::run_identity(point(100, 0.01, 0))));
  EXPECT_TRUE(store.run_wanted(engine::run_identity(point(1000, 0.01, 0))));
  // Only b's run is handed out.
  const auto claimed = store.claim_next_run({"w", {}, {}});
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->lease.run_id, engine::run_identity(point(1000, 0.01, 0)));
  EXPECT_EQ(store.campaigns_of_run(claimed->lease.run_id), (std::vector<std::int64_t>{a.id, b.id}));
  EXPECT_FALSE(store.claim_next_run({"w", {}, {}}));
  EXPECT_THROW(store.cancel_campaign(999), NotFoundError);
  // Starting the cancelled campaign again reactivates it.
  const auto resumed = store.create_campaign("a", "{}", grid({100, 1000}, {0.01}, 0));
  EXPECT_TRUE(resumed.resumed);
  EXPECT_EQ(store.find_campaign(a.id)->status, CampaignStatus::active);
  EXPECT_EQ(store.find_campaign(a.id)->progress.pending, 1);
}

TEST_F(Campaigns, ExtendReopensUnconvergedRunsWithTheirCheckpoint) {
  Store store = open();
  const auto c = store.create_campaign("c", "{}", grid({100, 1000}, {0.01}, 0, 20));
  // S = 100 (cheaper) first: converged; S = 1000: unconverged, with a checkpoint at strain 20.
  const auto converged = finish_next(store, engine::RunStatus::converged, c.id);
  auto claimed = store.claim_next_run({"w", {}, c.id});
  const std::vector<std::byte> state(100, std::byte{0x5a});
  ASSERT_EQ(store.save_checkpoint(claimed->lease, 20, state), WriteOutcome::stored);
  auto results = testing::distinct_results(1);
  results.status = engine::RunStatus::unconverged;
  ASSERT_EQ(store.finish_run(claimed->lease, results), WriteOutcome::stored);
  EXPECT_EQ(store.find_campaign(c.id)->status, CampaignStatus::done);
  const double cost_before = store.find_run(claimed->lease.run_id)->cost;

  EXPECT_EQ(store.extend_campaign(c.id, 50), 1);
  EXPECT_EQ(store.find_campaign(c.id)->status, CampaignStatus::active);
  const auto reopened = store.find_run(claimed->lease.run_id);
  EXPECT_EQ(reopened->state, RunState::pending);
  EXPECT_EQ(reopened->parameters.convergence.max_strain, 50);
  EXPECT_DOUBLE_EQ(reopened->cost, cost_before * 50 / 20);
  EXPECT_TRUE(reopened->statistics);  // the old statistics stay visible until replaced
  EXPECT_EQ(store.find_run(converged)->state, RunState::converged);

  const auto again = store.claim_next_run({"w", {}, c.id});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->lease.run_id, claimed->lease.run_id);
  EXPECT_EQ(again->parameters.convergence.max_strain, 50);
  ASSERT_TRUE(again->checkpoint);
  EXPECT_EQ(again->checkpoint->strain, 20);
  EXPECT_EQ(again->checkpoint->data, state);
  EXPECT_THROW(store.extend_campaign(c.id, -1), StoreError);
}

// Extended twice before its runs have run again (or extended with runs still to run): every
// run still to run gets the larger max_strain, not only the ones that had ended; a running run
// keeps the max_strain its worker runs to, and a converged one stays as it is.
TEST_F(Campaigns, ExtendRaisesTheRunsStillToRunToo) {
  Store store = open();
  const auto c = store.create_campaign("c", "{}", grid({100, 1000, 2000}, {0.01}, 0, 20));
  const auto converged = finish_next(store, engine::RunStatus::converged, c.id);
  const auto unconverged = finish_next(store, engine::RunStatus::unconverged, c.id);
  EXPECT_EQ(store.extend_campaign(c.id, 30), 2) << "the unconverged run and the one never run";
  // One of the two pending runs runs.
  const auto running = store.claim_next_run({"w", {}, c.id});
  ASSERT_TRUE(running);
  const double running_max_strain = running->parameters.convergence.max_strain;
  EXPECT_FALSE(unconverged.empty());
  std::string still_to_run;
  for (const auto& run : store.runs_of_campaign(c.id))
    if (run.state == RunState::pending) still_to_run = run.run_id;
  ASSERT_FALSE(still_to_run.empty());
  EXPECT_EQ(store.extend_campaign(c.id, 40), 1) << "the run still to run";
  EXPECT_EQ(store.find_run(still_to_run)->state, RunState::pending);
  EXPECT_EQ(store.find_run(still_to_run)->parameters.convergence.max_strain, 40);
  EXPECT_EQ(store.find_run(running->lease.run_id)->state, RunState::running);
  EXPECT_EQ(running_max_strain, 30);
  EXPECT_EQ(store.find_run(running->lease.run_id)->parameters.convergence.max_strain, 30);
  EXPECT_EQ(store.find_run(converged)->parameters.convergence.max_strain, 20);
  EXPECT_EQ(store.extend_campaign(c.id, 40), 0) << "nothing is below 40 that can grow";
}

TEST_F(Campaigns, CampaignAskingForMoreStrainGrowsASharedUnconvergedRun) {
  Store store = open();
  const auto a = store.create_campaign("a", "{}", grid({100}, {0.01}, 0, 20));
  finish_next(store, engine::RunStatus::unconverged, a.id);
  const auto b = store.create_campaign("b", "{}", grid({100}, {0.01}, 0, 40));
  EXPECT_EQ(b.new_runs, 0);
  const auto run = store.find_run(engine::run_identity(point(100, 0.01, 0)));
  EXPECT_EQ(run->state, RunState::pending);
  EXPECT_EQ(run->parameters.convergence.max_strain, 40);
  EXPECT_EQ(store.find_campaign(a.id)->status, CampaignStatus::active);
  // Asking for less changes nothing.
  const auto c = store.create_campaign("c", "{}", grid({100}, {0.01}, 0, 10));
  EXPECT_EQ(store.find_run(run->run_id)->parameters.convergence.max_strain, 40);
  EXPECT_EQ(c.runs, 1);
}

TEST_F(Campaigns, FailedRunsRetryOnlyWhenAsked) {
  Store store = open();
  const auto c = store.create_campaign("c", "{}", grid({100}, {0.01, 0.1}, 0));
  finish_next(store, engine::RunStatus::unstable, c.id);
  auto claimed = store.claim_next_run({"w", {}, c.id});
  ASSERT_EQ(store.fail_run(claimed->lease, "checkpoint did not restore: bad checksum"),
            WriteOutcome::stored);
  EXPECT_EQ(store.find_run(claimed->lease.run_id)->message,
            "checkpoint did not restore: bad checksum");
  EXPECT_FALSE(store.claim_next_run({"w", {}, c.id}));
  EXPECT_EQ(store.find_campaign(c.id)->progress.failed, 2);
  EXPECT_EQ(store.retry_failed_runs(c.id), 2);
  EXPECT_EQ(store.find_campaign(c.id)->progress.pending, 2);
  const auto retried = store.claim_next_run({"w", {}, c.id});
  ASSERT_TRUE(retried);
  EXPECT_EQ(retried->attempts, 2);
}

// overlap_bound is a finished run at a physical bound: counted on its own, not as a failure, and
// not retried (the same run would cross the bound again).
TEST_F(Campaigns, OverlapBoundRunsAreFinishedAndNotRetried) {
  Store store = open();
  const auto c = store.create_campaign("c", "{}", grid({100}, {0.01, 0.1}, 0));
  const std::string at_bound = finish_next(store, engine::RunStatus::overlap_bound, c.id);
  finish_next(store, engine::RunStatus::unstable, c.id);
  const auto campaign = store.find_campaign(c.id);
  EXPECT_EQ(campaign->progress.overlap_bound, 1);
  EXPECT_EQ(campaign->progress.failed, 1);
  EXPECT_EQ(campaign->status, CampaignStatus::done);
  EXPECT_EQ(store.find_run(at_bound)->state, RunState::overlap_bound);
  EXPECT_EQ(store.load_results(at_bound)->status, engine::RunStatus::overlap_bound);
  EXPECT_EQ(store.retry_failed_runs(c.id), 1);
  EXPECT_EQ(store.find_run(at_bound)->state, RunState::overlap_bound);
  EXPECT_EQ(store.find_campaign(c.id)->progress.pending, 1);
}

}  // namespace
}  // namespace granular::store
