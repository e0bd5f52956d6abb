// Claiming: order, leases that expire and are renewed, idempotent writes, checkpoints.
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "engine/identity.hpp"
#include "store_fixture.hpp"

namespace granular::store {
namespace {

using namespace std::chrono_literals;
using testing::point;
using testing::StoreTest;

class Leases : public StoreTest {};

TEST_F(Leases, ClaimsByPriorityThenCheapestFirst) {
  Store store = open();
  // cost ∝ sqrt(S)/I × grains × max_strain
  const auto expensive = point(10000, 0.001, 0.4);  // 100/0.001 = 1e5
  const auto cheap = point(100, 0.1, 0.4);          // 10/0.1 = 100
  const auto middle = point(1000, 0.01, 0.4);       // 31.6/0.01 = 3162
  auto big = point(100, 0.1, 0.0);                  // as cheap, but 4x the grains
  big.system.grains = 2000;
  store.create_campaign("c", "{}", std::vector{expensive, cheap, middle, big});
  EXPECT_LT(options().run_cost(cheap), options().run_cost(big));

  std::vector<std::string> order;
  for (int k = 0; k < 2; ++k) order.push_back(store.claim_next_run({"w", {}, {}})->lease.run_id);
  EXPECT_EQ(order[0], engine::run_identity(cheap));
  EXPECT_EQ(order[1], engine::run_identity(big));

  store.create_campaign("urgent", "{}", std::vector{expensive}, 5);      // raises its priority
  store.create_campaign("d", "{}", std::vector{point(100, 0.1, 1.0)});  // cheapest of all, priority 0
  EXPECT_EQ(store.claim_next_run({"w", {}, {}})->lease.run_id, engine::run_identity(expensive));
  EXPECT_EQ(store.claim_next_run({"w", {}, {}})->lease.run_id, engine::run_identity(point(100, 0.1, 1.0)));
  EXPECT_EQ(store.claim_next_run({"w", {}, {}})->lease.run_id, engine::run_identity(middle));
  EXPECT_FALSE(store.claim_next_run({"w", {}, {}}));
}

TEST_F(Leases, ACampaignListedInClaimOrderIsTheOrderItsRunsAreClaimedIn) {
  Store store = open();
  std::vector<engine::RunParameters> runs;
  for (double S : {100.0, 1000.0, 10000.0})
    for (double I : {0.001, 0.01, 0.1}) runs.push_back(point(S, I, 0.4));
  const auto c = store.create_campaign("c", "{}", runs);
  // Two of them are wanted urgently by another campaign (priority 3), one of them twice over.
  store.create_campaign("urgent", "{}", std::vector{point(10000, 0.001, 0.4), point(100, 0.1, 0.4)}, 3);
  std::vector<std::string> listed, claimed;
  for (const auto& run : store.runs_of_campaign(c.id, RunListing::by_claim)) listed.push_back(run.run_id);
  while (auto next = store.claim_next_run({"w", {}, c.id})) claimed.push_back(next->lease.run_id);
  EXPECT_EQ(listed, claimed);
  ASSERT_EQ(claimed.size(), 9u);
  EXPECT_EQ(claimed[0], engine::run_identity(point(100, 0.1, 0.4)));  // urgent and cheaper
  EXPECT_EQ(claimed[1], engine::run_identity(point(10000, 0.001, 0.4)));
  EXPECT_EQ(claimed[2], engine::run_identity(point(1000, 0.1, 0.4)));  // then cheapest first
  // by_point is (S, I, μp)
  const auto by_point = store.runs_of_campaign(c.id);
  EXPECT_EQ(by_point.front().run_id, engine::run_identity(point(100, 0.001, 0.4)));
}

TEST_F(Leases, ClaimIsLimitedToTheRequestedCampaign) {
  Store store = open();
  const auto a = store.create_campaign("a", "{}", std::vector{point(10000, 0.001, 0)});
  store.create_campaign("b", "{}", std::vector{point(100, 0.1, 0)});
  const auto claimed = store.claim_next_run({"w", {}, a.id});
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->lease.run_id, engine::run_identity(point(10000, 0.001, 0)));
  EXPECT_FALSE(store.claim_next_run({"w", {}, a.id}));
}

TEST_F(Leases, ClaimOfOneRunTakesThatRunOrNothing) {
  Store store = open();
  const auto expensive = point(10000, 0.001, 0);
  const auto cheap = point(100, 0.1, 0);
  const auto c = store.create_campaign("c", "{}", std::vector{expensive, cheap});
  // The dearer run, although the cheaper one would come first.
  const auto dear = store.claim_next_run({"w", {}, c.id, engine::run_identity(expensive)});
  ASSERT_TRUE(dear);
  EXPECT_EQ(dear->lease.run_id, engine::run_identity(expensive));
  // Taken already: nothing (not the next ready run).
  EXPECT_FALSE(store.claim_next_run({"w", {}, c.id, engine::run_identity(expensive)}));
  EXPECT_FALSE(store.claim_next_run({"w", {}, c.id, std::string("no-such-run")}));
  EXPECT_EQ(store.claim_next_run({"w", {}, c.id, {}})->lease.run_id,
            engine::run_identity(cheap));
}

TEST_F(Leases, ExpiredLeaseIsHandedToAnotherWorkerWithTheCheckpoint) {
  Store store = open();
  store.create_campaign("c", "{}", std::vector{point(100, 0.01, 0.4)});
  const auto first = store.claim_next_run({"node1", 60s, {}});
  ASSERT_TRUE(first);
  ASSERT_TRUE(first->lease_expires_ms);
  const std::vector<std::byte> state(64, std::byte{1});
  ASSERT_EQ(store.save_checkpoint(first->lease, 3.5, state), WriteOutcome::stored);

  advance_clock(59'000);
  EXPECT_FALSE(store.claim_next_run({"node2", 60s, {}}));
  EXPECT_EQ(store.renew_lease(first->lease, 60s), WriteOutcome::stored);
  advance_clock(59'000);  // 118 s after the claim, 59 s after the renewal
  EXPECT_FALSE(store.claim_next_run({"node2", 60s, {}}));
  advance_clock(2'000);

  const auto second = store.claim_next_run({"node2", 60s, {}});
  ASSERT_TRUE(second);
  EXPECT_EQ(second->lease.run_id, first->lease.run_id);
  EXPECT_GT(second->lease.lease_id, first->lease.lease_id);
  EXPECT_EQ(second->attempts, 2);
  ASSERT_TRUE(second->checkpoint);
  EXPECT_EQ(second->checkpoint->strain, 3.5);
  EXPECT_EQ(second->checkpoint->data, state);
  EXPECT_EQ(store.find_run(first->lease.run_id)->worker, "node2");

  // The first worker comes back: everything it sends is refused and changes nothing.
  const std::vector<std::byte> late(64, std::byte{2});
  EXPECT_EQ(store.save_checkpoint(first->lease, 4.0, late), WriteOutcome::stale_lease);
  EXPECT_EQ(store.renew_lease(first->lease, 60s), WriteOutcome::stale_lease);
  EXPECT_EQ(store.finish_run(first->lease, testing::distinct_results(1)),
            WriteOutcome::stale_lease);
  EXPECT_EQ(store.release_run(first->lease), WriteOutcome::stale_lease);
  EXPECT_EQ(store.load_checkpoint(first->lease.run_id)->data, state);
  EXPECT_EQ(store.find_run(first->lease.run_id)->state, RunState::running);
}

TEST_F(Leases, ResultSentTwiceChangesNothing) {
  Store store = open();
  store.create_campaign("c", "{}", std::vector{point(100, 0.01, 0.4)});
  const auto claimed = store.claim_next_run({"w", 60s, {}});
  const auto results = testing::distinct_results(5);
  ASSERT_EQ(store.finish_run(claimed->lease, results), WriteOutcome::stored);
  const auto after_first = store.find_run(claimed->lease.run_id);
  advance_clock(1000);
  auto different = testing::distinct_results(6);
  EXPECT_EQ(store.finish_run(claimed->lease, results), WriteOutcome::duplicate);
  EXPECT_EQ(store.finish_run(claimed->lease, different), WriteOutcome::duplicate);
  EXPECT_EQ(store.fail_run(claimed->lease, "late failure"), WriteOutcome::duplicate);
  EXPECT_EQ(store.save_checkpoint(claimed->lease, 99, std::vector<std::byte>(3)),
            WriteOutcome::run_finished);
  EXPECT_EQ(store.renew_lease(claimed->lease, 60s), WriteOutcome::run_finished);
  const auto after_second = store.find_run(claimed->lease.run_id);
  EXPECT_EQ(after_second->updated_ms, after_first->updated_ms);
  EXPECT_EQ(after_second->state, RunState::converged);
  EXPECT_EQ(testing::all_bits(*store.load_results(claimed->lease.run_id)),
            testing::all_bits(results));
  EXPECT_FALSE(store.load_checkpoint(claimed->lease.run_id));
}

TEST_F(Leases, CheckpointIsReplacedAndNeverGoesBack) {
  Store store = open();
  store.create_campaign("c", "{}", std::vector{point(100, 0.01, 0.4)});
  const auto claimed = store.claim_next_run({"w", {}, {}});
  const std::vector<std::byte> at1(1000, std::byte{1}), at2(10, std::byte{2}), at3(500, std::byte{3});
  EXPECT_EQ(store.save_checkpoint(claimed->lease, 1.0, at1), WriteOutcome::stored);
  EXPECT_EQ(store.save_checkpoint(claimed->lease, 2.0, at2), WriteOutcome::stored);
  EXPECT_EQ(store.load_checkpoint(claimed->lease.run_id)->data, at2);
  EXPECT_EQ(store.save_checkpoint(claimed->lease, 2.0, at2), WriteOutcome::duplicate);
  EXPECT_EQ(store.save_checkpoint(claimed->lease, 1.0, at1), WriteOutcome::duplicate);
  EXPECT_EQ(store.load_checkpoint(claimed->lease.run_id)->data, at2);
  EXPECT_EQ(store.save_checkpoint(claimed->lease, 3.0, at3), WriteOutcome::stored);
  const auto checkpoint = store.load_checkpoint(claimed->lease.run_id);
  EXPECT_EQ(checkpoint->strain, 3.0);
  EXPECT_EQ(checkpoint->data, at3);
  EXPECT_EQ(store.find_run(claimed->lease.run_id)->strain, 3.0);
  EXPECT_EQ(store.discard_checkpoint(claimed->lease), WriteOutcome::stored);
  EXPECT_FALSE(store.load_checkpoint(claimed->lease.run_id));
}

TEST_F(Leases, ProgressOnlyMovesForwardWithTheLiveEstimateOfMu) {
  Store store = open();
  store.create_campaign("c", "{}", std::vector{point(100, 0.01, 0.4)});
  const auto claimed = store.claim_next_run({"w", {}, {}});
  EXPECT_TRUE(std::isnan(store.find_run(claimed->lease.run_id)->live_mu));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(store.report_progress(claimed->lease, 0.25, nan, nan), WriteOutcome::stored);
  EXPECT_TRUE(std::isnan(store.find_run(claimed->lease.run_id)->live_mu));  // no samples yet
  EXPECT_EQ(store.report_progress(claimed->lease, 0.75, 0.31, 0.02), WriteOutcome::stored);
  EXPECT_EQ(store.report_progress(claimed->lease, 0.5, 0.5, 0.5), WriteOutcome::duplicate);
  const auto run = store.find_run(claimed->lease.run_id);
  EXPECT_EQ(run->strain, 0.75);
  EXPECT_EQ(run->live_mu, 0.31);
  EXPECT_EQ(run->live_mu_err, 0.02);
  EXPECT_EQ(store.report_progress({claimed->lease.run_id, claimed->lease.lease_id + 1}, 9, 0, 0),
            WriteOutcome::stale_lease);
  EXPECT_THROW(store.report_progress({"no-such-run", 1}, 1, 0, 0), NotFoundError);
}

TEST_F(Leases, ARunReleasedAfterItsCampaignWasCancelledIsCancelledNotPending) {
  Store store = open();
  const auto shared = point(100, 0.01, 0.4), own = point(100, 0.02, 0.4);
  const auto first = store.create_campaign("first", "{}", std::vector{shared, own}).id;
  store.create_campaign("second", "{}", std::vector{shared});
  const auto a = store.claim_next_run({"w", {}, {}, engine::run_identity(shared)});
  const auto b = store.claim_next_run({"w", {}, {}, engine::run_identity(own)});
  store.cancel_campaign(first);
  EXPECT_EQ(store.release_run(b->lease), WriteOutcome::stored);
  EXPECT_EQ(store.find_run(b->lease.run_id)->state, RunState::cancelled);
  EXPECT_EQ(store.release_run(a->lease), WriteOutcome::stored);  // "second" still wants it
  EXPECT_EQ(store.find_run(a->lease.run_id)->state, RunState::pending);
  EXPECT_EQ(store.find_campaign(first)->progress.running, 0);
}

TEST_F(Leases, LocalRunsAreResetAtStartUpRemoteLeasesAreNot) {
  const auto local_point = point(100, 0.01, 0.4), remote_point = point(100, 0.1, 0.4);
  LeaseRef remote;
  {
    Store store = open();
    store.create_campaign("c", "{}", std::vector{local_point, remote_point});
    remote = store.claim_next_run({"node1", 60s, {}})->lease;
    EXPECT_EQ(remote.run_id, engine::run_identity(remote_point));
    const auto local = store.claim_next_run({"local-1", {}, {}});
    EXPECT_FALSE(local->lease_expires_ms);
    store.save_checkpoint(local->lease, 1.25, std::vector<std::byte>(8, std::byte{7}));
    // The process dies here.
  }
  Store store = open();
  EXPECT_EQ(store.reset_interrupted_runs(), 1);
  const auto again = store.claim_next_run({"local-1", {}, {}});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->lease.run_id, engine::run_identity(local_point));
  EXPECT_EQ(again->checkpoint->strain, 1.25);
  // The remote worker carries on with its lease.
  EXPECT_EQ(store.renew_lease(remote, 60s), WriteOutcome::stored);
  EXPECT_EQ(store.release_run(remote), WriteOutcome::stored);
  EXPECT_EQ(store.find_run(remote.run_id)->state, RunState::pending);
}

// The store only reports facts; the planner (sched/planner.hpp, tests/sched) decides with them.
TEST_F(Leases, ClaimCandidatesCarryWhatThePlannerReads) {
  Store store = open();
  const auto remote_point = point(100, 0.1, 0.4), local_point = point(100, 0.05, 0.4),
             waiting_point = point(100, 0.02, 0.4);
  const auto c = store.create_campaign("c", "{}", std::vector{remote_point, local_point, waiting_point}, 2).id;
  const auto other = store.create_campaign("other", "{}", std::vector{point(1000, 0.1, 0.0)}).id;
  const auto remote = store.claim_next_run({"node1", 60s, c, engine::run_identity(remote_point)});
  const auto local = store.claim_next_run({"local-1", {}, c, engine::run_identity(local_point)});
  const auto abandoned = store.claim_next_run({"local-2", {}, other});
  store.cancel_campaign(other);  // its running run stays running until its holder notices

  const auto by_id = [](const std::vector<sched::Candidate>& runs) {
    std::map<std::string, sched::Candidate> out;
    for (const auto& run : runs) out[run.id] = run;
    return out;
  };
  auto runs = by_id(store.claim_candidates());
  ASSERT_EQ(runs.size(), 4u);
  const sched::Candidate& held_remotely = runs.at(remote->lease.run_id);
  EXPECT_EQ(held_remotely.status, sched::Status::running);
  EXPECT_EQ(held_remotely.lease_expires_ms, remote->lease_expires_ms);
  EXPECT_EQ(runs.at(local->lease.run_id).status, sched::Status::running);
  EXPECT_FALSE(runs.at(local->lease.run_id).lease_expires_ms);  // local: never expires
  const sched::Candidate& pending = runs.at(engine::run_identity(waiting_point));
  EXPECT_EQ(pending.status, sched::Status::pending);
  EXPECT_EQ(pending.priority, 2);
  EXPECT_EQ(pending.cost, options().run_cost(waiting_point));
  EXPECT_EQ(pending.warm_start, sched::WarmStart::none);
  EXPECT_TRUE(pending.wanted);
  EXPECT_FALSE(runs.at(abandoned->lease.run_id).wanted);  // only a cancelled campaign wants it
  EXPECT_EQ(by_id(store.claim_candidates(c)).size(), 3u);
  store.release_run(local->lease);
  EXPECT_EQ(by_id(store.claim_candidates(c)).at(local->lease.run_id).status, sched::Status::pending);
}

TEST_F(Leases, AWarmStartWaitsInTheSnapshotUntilItsSourceEndsUnstable) {
  Store store = open();
  const std::vector runs{point(100, 0.1, 0.4), point(100, 0.05, 0.4)};
  const std::vector<std::optional<std::size_t>> sources{std::nullopt, 0};
  const auto c = store.create_campaign("line", "{}", runs, 0, sources).id;
  const std::string source_id = engine::run_identity(runs[0]);
  const auto dependent = [&] {
    for (const auto& run : store.claim_candidates(c))
      if (run.id != source_id) return run;
    return sched::Candidate{};
  };
  EXPECT_EQ(dependent().warm_start, sched::WarmStart::waiting);
  const auto source = store.claim_next_run({"w", {}, c});
  ASSERT_EQ(source->lease.run_id, source_id);
  EXPECT_FALSE(store.claim_next_run({"w", {}, c}));  // the dependent is held back
  engine::RunResults unstable;
  unstable.status = engine::RunStatus::unstable;
  unstable.message = "overlap";
  store.finish_run(source->lease, unstable);
  EXPECT_EQ(dependent().warm_start, sched::WarmStart::source_gave_up);
  EXPECT_EQ(store.claim_next_run({"w", {}, c})->lease.run_id, dependent().id);  // it starts cold
}

// A source that ended without its end state (an archive leaves end states out) can never hand
// one over: before this rule its dependent waited for good and `granular run` on an archive
// ended with it still pending. A source that still has its end state keeps it waiting, for the
// handover a campaign's submission makes (hand_over_finished_sources).
TEST_F(Leases, AWarmStartStartsColdWhenItsFinishedSourceNoLongerHasItsEndState) {
  const std::vector<std::optional<std::size_t>> sources{std::nullopt, 0};
  Store store = open();
  for (const bool end_state_kept : {true, false}) {
    SCOPED_TRACE(end_state_kept ? "end state kept" : "end state gone");
    // One store, a campaign of its own runs for each case.
    const double S = end_state_kept ? 100 : 200;
    const std::vector runs{point(S, 0.1, 0.4), point(S, 0.05, 0.4)};
    const std::string source_id = engine::run_identity(runs[0]);
    const auto c =
        store.create_campaign(end_state_kept ? "kept" : "gone", "{}", runs, 0, sources).id;
    const auto source = store.claim_next_run({"w", {}, c});
    ASSERT_EQ(source->lease.run_id, source_id);
    if (end_state_kept) {
      const std::vector<std::byte> state(16, std::byte{7});
      ASSERT_EQ(store.save_checkpoint(source->lease, 2.0, state), WriteOutcome::stored);
    }
    engine::RunResults converged;
    converged.status = engine::RunStatus::converged;
    converged.strain = 2.0;
    store.finish_run(source->lease, converged);
    std::optional<sched::Candidate> dependent;
    for (const auto& run : store.claim_candidates(c))
      if (run.id != source_id) dependent = run;
    ASSERT_TRUE(dependent);
    if (end_state_kept) {
      EXPECT_EQ(dependent->warm_start, sched::WarmStart::waiting);
      EXPECT_FALSE(store.claim_next_run({"w", {}, c}));
    } else {
      EXPECT_EQ(dependent->warm_start, sched::WarmStart::source_gave_up);
      const auto claimed = store.claim_next_run({"w", {}, c});
      ASSERT_TRUE(claimed);
      EXPECT_EQ(claimed->lease.run_id, dependent->id);
      EXPECT_FALSE(claimed->checkpoint);  // it starts cold
    }
  }
}

}  // namespace
}  // namespace granular::store
