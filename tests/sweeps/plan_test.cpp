// The scheduling plan driven by a fake runner: no physics, only the order kept and the bookkeeping.
#include "sweeps/plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <map>

namespace granular::sweeps {
namespace {

// Runs tickets "instantly": wait() ends the oldest running ticket with the next outcome scripted
// for its id (finished when nothing is scripted). It records what it saw.
class FakeRunner : public Runner {
 public:
  explicit FakeRunner(std::size_t slots) : slots_(slots) {}
  std::size_t slots() const override { return slots_; }
  void start(const RunTicket& ticket) override {
    started.push_back(ticket);
    running_.push_back(ticket.id);
    max_concurrent = std::max(max_concurrent, running_.size());
  }
  Completion wait() override {
    std::string id = running_.front();
    running_.pop_front();
    Outcome outcome = Outcome::finished;
    if (stopping_) outcome = Outcome::interrupted;
    else if (auto& script = scripted[id]; !script.empty()) outcome = script.front(), script.pop_front();
    if (outcome == Outcome::finished) ++finished_count[id];
    ++completions;
    return {id, outcome};
  }
  void stop() override { stopping_ = true; }

  std::map<std::string, std::deque<Outcome>> scripted;
  std::vector<RunTicket> started;
  std::map<std::string, int> finished_count;
  std::size_t max_concurrent = 0, completions = 0;

 private:
  std::size_t slots_;
  std::deque<std::string> running_;
  bool stopping_ = false;
};

std::vector<std::string> ids_of(const std::vector<RunTicket>& tickets) {
  std::vector<std::string> ids;
  for (const auto& t : tickets) ids.push_back(t.id);
  return ids;
}

auto never = [] { return false; };

std::string numbered(int k) {
  std::string id = "r";
  id.append(std::to_string(k));  // not "r" + to_string(k): GCC 12 -O3 warns falsely (PR 105651)
  return id;
}

// The ids next() hands out until nothing is ready, on a copy (the plan itself is unchanged).
std::vector<std::string> start_order(Plan plan) {
  std::vector<std::string> ids;
  while (auto ticket = plan.next()) ids.push_back(ticket->id);
  return ids;
}

TEST(Plan, StartsRunsInTheOrderGiven) {
  // The order is the store's claim order (tests/sweeps/campaign_runner_test.cpp); the plan keeps it.
  Plan plan({{"c"}, {"a"}, {"d"}, {"b"}});
  FakeRunner runner(1);
  EXPECT_EQ(drive(plan, runner, never), 4u);
  EXPECT_EQ(ids_of(runner.started), (std::vector<std::string>{"c", "a", "d", "b"}));
  EXPECT_TRUE(plan.done());
  EXPECT_EQ(plan.counts().finished, 4u);
}

TEST(Plan, IdenticalRunIdsAreOneRun) {
  Plan plan({{"x"}, {"y"}, {"x", RunState::finished}, {"y", RunState::cancelled}});
  EXPECT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan.run("x").state, RunState::pending);  // the first description wins
  FakeRunner runner(2);
  EXPECT_EQ(drive(plan, runner, never), 2u);
  EXPECT_EQ(runner.finished_count["x"], 1);
  EXPECT_EQ(runner.finished_count["y"], 1);
}

TEST(Plan, NeverRunsMoreThanTheRunnerHasSlots) {
  std::vector<RunDescription> runs;
  for (int k = 0; k < 10; ++k) runs.push_back({numbered(k)});
  Plan plan(runs);
  FakeRunner runner(3);
  drive(plan, runner, never);
  EXPECT_EQ(runner.max_concurrent, 3u);
  EXPECT_EQ(runner.started.size(), 10u);
}

TEST(Plan, FailedRunsAreNotRetriedUnlessAsked) {
  Plan plan({{"bad"}, {"good"}});
  FakeRunner runner(1);
  runner.scripted["bad"] = {Outcome::failed};
  EXPECT_EQ(drive(plan, runner, never), 2u);
  EXPECT_EQ(plan.run("bad").state, RunState::failed);
  EXPECT_EQ(plan.run("bad").attempts, 1);
  EXPECT_EQ(plan.run("good").state, RunState::finished);  // the campaign went on
  EXPECT_TRUE(plan.done());
}

TEST(Plan, RetryGivesAFailedRunMoreAttemptsUpToTheMaximum) {
  Plan plan({{"flaky"}, {"hopeless"}}, {.retry_failed = true, .max_attempts = 3});
  FakeRunner runner(1);
  runner.scripted["flaky"] = {Outcome::failed, Outcome::failed};  // third attempt succeeds
  runner.scripted["hopeless"] = {Outcome::failed, Outcome::failed, Outcome::failed, Outcome::failed};
  drive(plan, runner, never);
  EXPECT_EQ(plan.run("flaky").state, RunState::finished);
  EXPECT_EQ(plan.run("hopeless").state, RunState::failed);
  EXPECT_EQ(plan.run("hopeless").attempts, 3);
  std::vector<int> attempts;
  for (const auto& t : runner.started)
    if (t.id == "hopeless") attempts.push_back(t.attempt);
  EXPECT_EQ(attempts, (std::vector<int>{1, 2, 3}));
}

TEST(Plan, RetryAppliesToRunsThatFailedInAnEarlierSession) {
  std::vector<RunDescription> stored = {{"old-failure", RunState::failed, 1},
                                        {"exhausted", RunState::failed, 3}};
  EXPECT_TRUE(start_order(Plan(stored)).empty());
  Plan retrying(stored, {.retry_failed = true, .max_attempts = 3});
  EXPECT_EQ(start_order(retrying), (std::vector<std::string>{"old-failure"}));
  EXPECT_EQ(retrying.next()->attempt, 2);
}

TEST(Plan, CompletingARunThatIsNotRunningIsAProgrammingError) {
  Plan plan({{"a"}});
  EXPECT_THROW(plan.complete("a", Outcome::finished), std::logic_error);
  EXPECT_THROW(plan.complete("nope", Outcome::finished), std::logic_error);
}

TEST(Plan, StopInterruptsRunningRunsWhichStayPendingWithoutSpendingAnAttempt) {
  Plan plan({{"a"}, {"b"}, {"c"}, {"d"}});
  FakeRunner runner(2);
  std::size_t polls = 0;
  // Stop on the third poll: two runs have finished by then, two are left.
  drive(plan, runner, [&] { return ++polls > 2; });
  auto counts = plan.counts();
  EXPECT_EQ(counts.running, 0u);
  EXPECT_EQ(counts.finished + counts.pending, 4u);
  EXPECT_GE(counts.pending, 2u);
  for (const auto& id : {"a", "b", "c", "d"}) EXPECT_EQ(plan.run(id).attempts, 0);
}

TEST(Plan, ResumeAfterInterruptionRunsEveryRunExactlyOnce) {
  std::vector<RunDescription> stored;
  for (int k = 0; k < 12; ++k) stored.push_back({numbered(k)});
  FakeRunner runner(2);
  // Several sessions, each stopped after a few polls; a session rebuilds its plan from the
  // stored states, as `granular run` does after a crash or a SIGTERM.
  for (int session = 0; session < 20; ++session) {
    Plan plan(stored);
    if (plan.done()) break;
    std::size_t polls = 0;
    FakeRunner session_runner(2);
    drive(plan, session_runner, [&] { return ++polls > 3; });
    for (auto& run : stored) run.state = plan.run(run.id).state;
    for (const auto& [id, count] : session_runner.finished_count) runner.finished_count[id] += count;
  }
  for (const auto& run : stored) {
    EXPECT_EQ(run.state, RunState::finished) << run.id;
    EXPECT_EQ(runner.finished_count[run.id], 1) << run.id;
  }
}

TEST(Plan, AFreeSlotWithNothingReadyAsksForRunsWhileAnotherRunGoesOn) {
  // Two columns' runs a and b; a ends first (the fake runner ends the oldest first). Its free
  // slot finds nothing ready, so when_idle is asked while b is still going, and the run it adds
  // (a's next, a refinement decided on a's column alone) starts beside b, not after it.
  Plan plan({{"a"}, {"b"}});
  FakeRunner runner(2);
  std::vector<std::size_t> running_when_asked;
  const auto when_idle = [&](Plan& p) {
    running_when_asked.push_back(p.counts().running);
    if (running_when_asked.size() == 1) {
      EXPECT_EQ(p.add({{"a2"}, {"a", RunState::finished}}), 1u);  // a: held already
    }
  };
  EXPECT_EQ(drive(plan, runner, never, when_idle), 3u);
  EXPECT_EQ(ids_of(runner.started), (std::vector<std::string>{"a", "b", "a2"}));
  // Asked once when a ended (b running), once when b ended (a2 running); never with nothing
  // running (the drive ends then, and its caller decides with every run ended), and never
  // twice without a completion between.
  EXPECT_EQ(running_when_asked, (std::vector<std::size_t>{1, 1}));
  EXPECT_EQ(runner.max_concurrent, 2u);
  EXPECT_EQ(plan.counts().finished, 3u);
  EXPECT_TRUE(plan.done());
}

// A run the plan finished that the store has reopened (a refinement's more strain on it, decided
// on a free slot while another run goes on) comes back pending: it starts again in that slot.
// One that comes back finished, or running, is left as it is.
TEST(Plan, AFinishedRunTheStoreReopenedRunsAgain) {
  Plan plan({{"a"}, {"b"}});
  FakeRunner runner(2);
  int asked = 0;
  const auto when_idle = [&](Plan& p) {
    if (++asked == 1) {
      EXPECT_EQ(p.add({{"a", RunState::finished}, {"b", RunState::pending}}), 0u);
      EXPECT_EQ(p.add({{"a", RunState::pending}}), 1u);  // reopened
    }
  };
  EXPECT_EQ(drive(plan, runner, never, when_idle), 3u);
  EXPECT_EQ(ids_of(runner.started), (std::vector<std::string>{"a", "b", "a"}));
  EXPECT_EQ(plan.counts().finished, 2u);
  EXPECT_TRUE(plan.done());
}

TEST(Plan, NothingIsAskedWhileARunIsReady) {
  Plan plan({{"a"}, {"b"}, {"c"}});
  FakeRunner runner(1);
  std::size_t asked = 0;
  drive(plan, runner, never, [&](Plan&) { ++asked; });
  EXPECT_EQ(asked,
            0u);  // one slot: each completion found the next run ready, the last none running
}

TEST(Plan, ARunLeftRunningByADeadProcessIsReadyAgain) {
  Plan plan({{"orphan", RunState::running}, {"done", RunState::finished}});
  EXPECT_EQ(start_order(plan), (std::vector<std::string>{"orphan"}));
  EXPECT_EQ(plan.counts().pending, 1u);
  EXPECT_EQ(plan.counts().finished, 1u);
}

// Warm start along I: a line a (I high) -> b -> c (I low), each after its neighbour, plus an
// independent d, given in the store's claim order a, b, c, d: a run that waits for its source
// lets the next ready one start first.
std::vector<RunDescription> warm_line() {
  RunDescription a{"a"}, b{"b"}, c{"c"}, d{"d"};
  b.after = "a";
  c.after = "b";
  return {a, b, c, d};
}

TEST(Plan, AWarmStartedRunStartsOnlyAfterItsSourceHasFinished) {
  Plan plan(warm_line());
  // Only the line's head and the independent run are ready at first.
  EXPECT_EQ(start_order(plan), (std::vector<std::string>{"a", "d"}));
  FakeRunner runner(2);
  EXPECT_EQ(drive(plan, runner, never), 4u);
  // With two slots: a and d together; b once a has ended; c once b has (the fake runner ends
  // the oldest running ticket first: a, then d, then b).
  EXPECT_EQ(ids_of(runner.started), (std::vector<std::string>{"a", "d", "b", "c"}));
  EXPECT_EQ(plan.counts().finished, 4u);
  EXPECT_TRUE(plan.done());
}

TEST(Plan, AWarmStartWaitsForItsSourcesRetryAndGoesOnAfterAFinalFailure) {
  // Retried: the dependent waits for the source's second attempt.
  Plan retrying(warm_line(), {.retry_failed = true, .max_attempts = 3});
  FakeRunner runner(1);
  runner.scripted["a"] = {Outcome::failed, Outcome::finished};
  drive(retrying, runner, never);
  EXPECT_EQ(ids_of(runner.started), (std::vector<std::string>{"a", "a", "b", "c", "d"}));

  // Not retried: the failure is settled, and the dependent goes (the store starts it cold if its
  // source ended unstable, or holds it back).
  Plan once(warm_line());
  FakeRunner single(1);
  single.scripted["a"] = {Outcome::failed};
  drive(once, single, never);
  EXPECT_EQ(ids_of(single.started), (std::vector<std::string>{"a", "b", "c", "d"}));
  EXPECT_EQ(once.counts().failed, 1u);
  EXPECT_EQ(once.counts().finished, 3u);
}

TEST(Plan, AWarmStartWhoseSourceIsNotInThePlanDoesNotWait) {
  RunDescription lone{"lone"};
  lone.after = "elsewhere";
  Plan plan({lone});
  EXPECT_EQ(start_order(plan), (std::vector<std::string>{"lone"}));
}

}  // namespace
}  // namespace granular::sweeps
