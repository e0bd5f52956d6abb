// Runs added by a campaign's refinement: one transaction with the provenance saying why; the
// same decision recorded twice (a replay after a crash) adds nothing; the campaign reopens.
#include "engine/identity.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using testing::point;
using testing::StoreTest;

class Refinements : public StoreTest {};

TEST_F(Refinements, AddedRunsAreOrdinaryRunsWithTheirReasonAndAReplayAddsNothing) {
  Store store = open();
  const std::vector<engine::RunParameters> grid = {point(100, 0.1, 0), point(100, 0.01, 0)};
  const auto created = store.create_campaign("adaptive", "{}", grid);
  auto claimed = store.claim_next_run({"w", {}, created.id});
  while (claimed) {
    auto results = testing::distinct_results(3);
    results.status = engine::RunStatus::converged;
    ASSERT_EQ(store.finish_run(claimed->lease, results), WriteOutcome::stored);
    claimed = store.claim_next_run({"w", {}, created.id});
  }
  ASSERT_EQ(store.find_campaign(created.id)->status, CampaignStatus::done);

  const std::vector<RefinedRun> decision = {
      {point(100, 0.00316, 0), "target isostatic; bracket [0.00316, 0.01]"},
      {point(100, 0.1, 0), "a point the grid has"}};
  const RefinedRunsAdded first = store.add_refined_runs(created.id, decision);
  ASSERT_EQ(first.run_ids.size(), 1u);  // the grid's run is already in the campaign
  EXPECT_EQ(first.new_runs, 1);
  EXPECT_EQ(first.run_ids[0], engine::run_identity(decision[0].parameters));
  const auto campaign = store.find_campaign(created.id);
  EXPECT_EQ(campaign->status, CampaignStatus::active);
  EXPECT_EQ(campaign->progress.total, 3);
  EXPECT_EQ(campaign->progress.pending, 1);
  const auto provenance = store.provenance_of(first.run_ids[0]);
  ASSERT_EQ(provenance.size(), 1u);
  EXPECT_EQ(provenance[0].note, "refine[" + std::to_string(created.id) +
                                    "]: target isostatic; bracket [0.00316, 0.01]");

  // Replayed (the process died after the decision's commit and decided again): nothing new.
  const RefinedRunsAdded again = store.add_refined_runs(created.id, decision);
  EXPECT_TRUE(again.run_ids.empty());
  EXPECT_EQ(store.find_campaign(created.id)->progress.total, 3);
  EXPECT_EQ(store.provenance_of(first.run_ids[0]).size(), 1u);
  const auto records = store.refinements_of_campaign(created.id);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].run_id, first.run_ids[0]);
  EXPECT_EQ(records[0].why, "target isostatic; bracket [0.00316, 0.01]");

  // The added run is claimed like any other.
  const auto next = store.claim_next_run({"w", {}, created.id});
  ASSERT_TRUE(next);
  EXPECT_EQ(next->lease.run_id, first.run_ids[0]);
}

TEST_F(Refinements, AWarmStartedRunNamesItsSourceAndWaitsForItsEndState) {
  Store store = open();
  const std::vector<engine::RunParameters> grid = {point(100, 0.1, 0)};
  const auto created = store.create_campaign("adaptive", "{}", grid);
  const std::string source =
      testing::finish_next_with_end_state(store, created.id, engine::RunStatus::converged, 3);
  ASSERT_FALSE(source.empty());
  EXPECT_EQ(store.campaign_runs_with_checkpoint(created.id), std::vector<std::string>{source});

  RefinedRun warm{point(100, 0.0316, 0), "target isostatic; warm", source, 20};
  const RefinedRunsAdded added = store.add_refined_runs(created.id, std::vector<RefinedRun>{warm});
  ASSERT_EQ(added.run_ids.size(), 1u);
  EXPECT_EQ(added.run_ids[0], engine::warm_start_identity(warm.parameters, source, 20));
  EXPECT_EQ(added.run_ids[0], refined_run_identity(warm));
  EXPECT_NE(added.run_ids[0], engine::run_identity(warm.parameters));
  EXPECT_EQ(store.find_run(added.run_ids[0])->warm_start_from, source);
  EXPECT_EQ(store.warm_start_dependents(source).size(), 1u);
  EXPECT_FALSE(store.claim_next_run({"w", {}, created.id}));  // no starting state yet
  EXPECT_TRUE(store.add_refined_runs(created.id, std::vector<RefinedRun>{warm}).run_ids.empty());
}

// More strain on a run the campaign has (a crossing whose error is its runs' noise): the
// unconverged run reopens with the larger max_strain and goes on from its checkpoint, with the
// reason in its provenance; replayed, nothing changes; a run of another campaign is refused.
TEST_F(Refinements, MoreStrainReopensTheUnconvergedRunFromItsCheckpointOnceWithItsReason) {
  Store store = open();
  const auto created = store.create_campaign("adaptive", "{}", std::vector{point(100, 0.01, 0)});
  const std::string run_id =
      testing::finish_next_with_end_state(store, created.id, engine::RunStatus::unconverged, 20);
  ASSERT_FALSE(run_id.empty());
  ASSERT_EQ(store.find_campaign(created.id)->status, CampaignStatus::done);

  RefinedRun more{{}, "target isostatic; more strain"};
  more.continue_run_id = run_id;
  more.max_strain = 47;
  const RefinedRunsAdded added = store.add_refined_runs(created.id, std::vector<RefinedRun>{more});
  ASSERT_EQ(added.run_ids, std::vector<std::string>{run_id});
  EXPECT_EQ(added.new_runs, 0);
  const auto reopened = store.find_run(run_id);
  EXPECT_EQ(reopened->state, RunState::pending);
  EXPECT_EQ(reopened->parameters.convergence.max_strain, 47);
  EXPECT_EQ(reopened->checkpoint_strain, 20);  // where it goes on from (the budget reads it)
  EXPECT_EQ(store.find_campaign(created.id)->status, CampaignStatus::active);
  const auto records = store.refinements_of_campaign(created.id);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].run_id, run_id);
  EXPECT_EQ(records[0].why, "target isostatic; more strain");

  // Replayed: its max_strain is there already.
  EXPECT_TRUE(store.add_refined_runs(created.id, std::vector<RefinedRun>{more}).run_ids.empty());
  EXPECT_EQ(store.refinements_of_campaign(created.id).size(), 1u);

  // It goes on from its checkpoint, with its run id and the new max_strain.
  const auto again = store.claim_next_run({"w", {}, created.id});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->lease.run_id, run_id);
  EXPECT_EQ(again->parameters.convergence.max_strain, 47);
  ASSERT_TRUE(again->checkpoint);
  EXPECT_EQ(again->checkpoint->strain, 20);

  // Not the campaign's run: refused, nothing written.
  const auto other = store.create_campaign("other", "{}", std::vector{point(100, 0.1, 0)});
  EXPECT_THROW(store.add_refined_runs(other.id, std::vector<RefinedRun>{more}), StoreError);
}

TEST_F(Refinements, ACancelledCampaignIsNotRefinedAndAnUnknownOneIsNotFound) {
  Store store = open();
  const auto created = store.create_campaign("adaptive", "{}", std::vector{point(100, 0.1, 0)});
  store.cancel_campaign(created.id);
  const std::vector<RefinedRun> decision = {{point(100, 0.01, 0), "why"}};
  EXPECT_THROW(store.add_refined_runs(created.id, decision), ConflictError);
  EXPECT_THROW(store.add_refined_runs(created.id + 1, decision), NotFoundError);
  EXPECT_EQ(store.find_campaign(created.id)->progress.total, 1);
}

TEST_F(Refinements, RefinableCampaignsMentioningAreTheActiveAndDoneOnesWithTheText) {
  Store store = open();
  const auto refined = store.create_campaign("refined", R"({"refine": {}})", std::vector{point(100, 0.1, 0)});
  store.create_campaign("fixed", "{}", std::vector{point(100, 0.01, 0)});
  const auto cancelled =
      store.create_campaign("gone", R"({"refine": {}})", std::vector{point(200, 0.1, 0)});
  store.cancel_campaign(cancelled.id);
  // Active (its run pending): a column whose runs have ended may be decided meanwhile.
  auto listed = store.refinable_campaigns_mentioning("\"refine\"");
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].id, refined.id);
  while (auto claimed = store.claim_next_run({"w", {}, {}})) {
    auto results = testing::distinct_results(3);
    results.status = engine::RunStatus::converged;
    store.finish_run(claimed->lease, results);
  }
  listed = store.refinable_campaigns_mentioning("\"refine\"");  // done now
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].id, refined.id);
  EXPECT_EQ(listed[0].name, "refined");
  EXPECT_EQ(listed[0].results_revision, store.find_campaign(refined.id)->results_revision);
}

}  // namespace
}  // namespace granular::store
