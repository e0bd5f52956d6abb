// The one planner on hand-made snapshots: no physics, no SQL, no threads (as ninja tests its
// Plan). The store's claim (tests/store/leases_test.cpp) and `granular run`'s plan
// (tests/sweeps/plan_test.cpp) check the same rule through their own facts.
#include "sched/planner.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace granular::sched {
namespace {

Candidate run(std::string id, Status status = Status::pending) {
  Candidate candidate;
  candidate.id = std::move(id);
  candidate.status = status;
  return candidate;
}

const Rules at_noon{.now_ms = 12'000};

std::vector<std::string> ready_in_claim_order(std::vector<Candidate> runs, const Rules& rules) {
  std::vector<std::string> ids;
  while (auto chosen = choose(runs, rules)) {
    ids.push_back(runs[*chosen].id);
    runs[*chosen].status = Status::running;  // taken, as a claim does
  }
  return ids;
}

TEST(Planner, APendingRunIsReady) { EXPECT_TRUE(is_ready(run("a"), at_noon)); }

TEST(Planner, ARunningRunIsReadyOnlyOnceItsLeaseHasExpired) {
  Candidate local = run("local", Status::running);  // a live local process: no expiry
  EXPECT_FALSE(is_ready(local, at_noon));
  Candidate remote = run("remote", Status::running);
  remote.lease_expires_ms = 12'001;
  EXPECT_FALSE(is_ready(remote, at_noon));
  remote.lease_expires_ms = 12'000;  // expires now: its worker vanished
  EXPECT_TRUE(is_ready(remote, at_noon));
  remote.lease_expires_ms = 1;
  EXPECT_TRUE(is_ready(remote, at_noon));
}

TEST(Planner, FinishedAndCancelledRunsAreNeverReady) {
  const Rules retrying{.retry_failed = true};
  for (const Rules& rules : {at_noon, retrying}) {
    EXPECT_FALSE(is_ready(run("done", Status::finished), rules));
    EXPECT_FALSE(is_ready(run("gone", Status::cancelled), rules));
  }
}

TEST(Planner, AFailedRunIsReadyOnlyWithRetryAndWhileAttemptsAreLeft) {
  Candidate failed = run("flaky", Status::failed);
  failed.failures = 2;
  EXPECT_FALSE(is_ready(failed, at_noon));
  EXPECT_TRUE(is_ready(failed, {.retry_failed = true, .max_attempts = 3}));
  failed.failures = 3;
  EXPECT_FALSE(is_ready(failed, {.retry_failed = true, .max_attempts = 3}));
  EXPECT_TRUE(is_ready(failed, {.retry_failed = true, .max_attempts = 4}));
}

TEST(Planner, AWarmStartWaitsForItsSourceAndGoesOnceHandedOverOrTheSourceGaveUp) {
  Candidate dependent = run("dependent");
  dependent.warm_start = WarmStart::waiting;
  EXPECT_FALSE(is_ready(dependent, at_noon));
  dependent.warm_start = WarmStart::handed_over;
  EXPECT_TRUE(is_ready(dependent, at_noon));
  dependent.warm_start = WarmStart::source_gave_up;  // e.g. unstable: it starts cold
  EXPECT_TRUE(is_ready(dependent, at_noon));
  // The wait holds whatever else the run's facts say: an expired lease does not release it.
  Candidate expired = run("expired", Status::running);
  expired.lease_expires_ms = 0;
  expired.warm_start = WarmStart::waiting;
  EXPECT_FALSE(is_ready(expired, at_noon));
}

TEST(Planner, ARunNoActiveCampaignWantsIsNotReady) {
  Candidate unwanted = run("paused");
  unwanted.wanted = false;  // its campaigns are cancelled, or not the one the claimer serves
  EXPECT_FALSE(is_ready(unwanted, at_noon));
  EXPECT_FALSE(choose(std::vector{unwanted}, at_noon));
}

TEST(Planner, ChoosesByPriorityThenCostThenRunId) {
  std::vector<Candidate> runs = {run("c"), run("b"), run("a"), run("dear"), run("urgent")};
  runs[0].cost = runs[1].cost = runs[2].cost = 1.0;
  runs[3].cost = 5.0;
  runs[4].cost = 9.0;
  runs[4].priority = 1;
  EXPECT_EQ(ready_in_claim_order(runs, at_noon), (std::vector<std::string>{"urgent", "a", "b", "c", "dear"}));
}

TEST(Planner, ChoosesOnlyAmongReadyRunsAndNothingWhenNoneIs) {
  std::vector<Candidate> runs = {run("held", Status::running), run("done", Status::finished), run("waits")};
  runs[2].warm_start = WarmStart::waiting;
  runs[2].priority = 5;
  EXPECT_FALSE(choose(runs, at_noon));
  runs.push_back(run("free"));
  runs.back().cost = 100;
  EXPECT_EQ(ready_in_claim_order(runs, at_noon), (std::vector<std::string>{"free"}));
  EXPECT_FALSE(choose(std::vector<Candidate>{}, at_noon));
}

TEST(Planner, TheClaimOrderIsAStrictTotalOrder) {
  const Candidate a = run("a"), b = run("b");
  EXPECT_FALSE(claim_order(a, a));
  EXPECT_NE(claim_order(a, b), claim_order(b, a));
  EXPECT_TRUE(claim_order(OrderKey{0, 1.0, "z"}, OrderKey{0, 2.0, "a"}));    // cost before id
  EXPECT_TRUE(claim_order(OrderKey{1, 9.0, "z"}, OrderKey{0, 1.0, "a"}));    // priority before cost
  EXPECT_FALSE(claim_order(OrderKey{0, 1.0, "b"}, OrderKey{0, 1.0, "a"}));
}

TEST(Planner, StatusesHaveNames) {
  EXPECT_STREQ(to_string(Status::pending), "pending");
  EXPECT_STREQ(to_string(Status::cancelled), "cancelled");
}

}  // namespace
}  // namespace granular::sched
