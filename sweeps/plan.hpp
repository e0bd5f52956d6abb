#pragma once
// The scheduling plan of a campaign, in the spirit of ninja's: pure bookkeeping of which runs
// this process has started and how they ended, for `granular run`. Which run is ready is the one
// planner's rule (sched/planner.hpp), asked with the plan's own knowledge (a run it started is
// running with a lease that never expires; a source that finished here has handed over). It
// knows nothing of physics, threads or the store; a Runner executes the tickets and feeds
// completions back, and drive() keeps the runner's slots busy until nothing is left to do.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sched/planner.hpp"

namespace granular::sweeps {

// Where a run stands, as far as scheduling is concerned: the planner's statuses (in a plan,
// `running` means handed to the runner by this plan).
using RunState = sched::Status;
using sched::to_string;

struct RunDescription {
  std::string id;       // run identity (content hash): the same id is one run
  RunState state = RunState::pending;
  int attempts = 0;     // starts that ended in a failure so far
  // A run this one starts after (warm start: it needs that run's end state): it is not ready
  // until that run is settled in this plan (finished, or failed and not to be retried). Empty,
  // or a run the plan does not hold: no wait.
  std::string after = {};
};

struct PlanOptions {
  bool retry_failed = false;  // give failed runs another attempt
  int max_attempts = 3;       // a failed run is not retried once it has failed this often
};

struct RunTicket {
  std::string id;
  int attempt = 1;  // 1 for the first start, 2 for the first retry, ...
};

// What the runner reports when a ticket ends.
enum class Outcome {
  finished,     // statistics stored (converged or unconverged)
  failed,       // unstable or an error, recorded with its message
  interrupted,  // stopped on request, checkpoint saved: pending again, no attempt spent
};

struct PlanCounts {
  std::size_t total = 0, pending = 0, running = 0, finished = 0, failed = 0, cancelled = 0;
};

class Plan {
 public:
  // `runs` in the order they are to start: the planner's claim order (sched::claim_order, as
  // store::RunListing::by_claim lists them; the plan keeps the order given, so that `granular
  // run` starts runs in the order every other claimer takes them). Runs listed twice (same id) are one run; the first description
  // wins. A run found `running` (a process that died holding it) is pending again.
  explicit Plan(std::vector<RunDescription> runs, PlanOptions options = {});

  // Runs found while the plan is driven (like ninja's dyndep: a refinement's runs, decided
  // once a column's runs have ended), after those it holds, in the order given; a run it holds
  // already is left as it is, except one it holds as finished that comes in pending: the store
  // reopened it (a refinement's more strain on it), so it is pending here again. Returns how
  // many were new or reopened.
  std::size_t add(std::vector<RunDescription> runs);

  // The first ready run in the given order, marked running; nullopt when nothing is ready. (Cancelling is
  // the store's: a cancelled campaign's runs come in as cancelled, or give up while running.)
  std::optional<RunTicket> next();

  void complete(const std::string& id, Outcome outcome);

  // Nothing is running and nothing is ready.
  bool done() const;
  PlanCounts counts() const;
  const RunDescription& run(const std::string& id) const;
  std::size_t size() const { return runs_.size(); }

 private:
  bool is_ready(const RunDescription& run) const;
  sched::WarmStart warm_start(const RunDescription& run) const;

  PlanOptions options_;
  std::vector<RunDescription> runs_;
  std::map<std::string, std::size_t> index_;
};

// Executes tickets. start() must not block for the run's duration; wait() blocks until some
// started ticket ends and reports it. stop() asks every running ticket to end soon (checkpoint,
// Outcome::interrupted); their completions still arrive through wait().
class Runner {
 public:
  virtual ~Runner() = default;
  virtual std::size_t slots() const = 0;  // how many tickets may run at once
  virtual void start(const RunTicket& ticket) = 0;
  struct Completion {
    std::string id;
    Outcome outcome;
  };
  virtual Completion wait() = 0;
  virtual void stop() = 0;
};

// Starts ready runs while slots are free, feeds completions back, until the plan is done or
// `stop_requested()` turns true (then it stops the runner and collects what is running).
// `when_idle(plan)` is asked, at most once after each completion, when a slot is free, nothing
// is ready and a run is still going: it may add runs to the plan (Plan::add), which then start
// in the free slot. With nothing running the drive ends instead (the caller decides what comes
// next with every run ended). Returns the number of tickets started.
template <typename StopRequested, typename WhenIdle>
std::size_t drive(Plan& plan, Runner& runner, StopRequested stop_requested, WhenIdle when_idle) {
  std::size_t started = 0, running = 0;
  bool stopping = false, may_ask = true;
  for (;;) {
    if (!stopping && stop_requested()) {
      stopping = true;
      if (running > 0) runner.stop();
    }
    while (!stopping && running < runner.slots()) {
      auto ticket = plan.next();
      if (!ticket && may_ask && running > 0) {
        may_ask = false;
        when_idle(plan);
        ticket = plan.next();
      }
      if (!ticket) break;
      runner.start(*ticket);
      ++started, ++running;
    }
    if (running == 0) break;
    Runner::Completion completion = runner.wait();
    --running;
    plan.complete(completion.id, completion.outcome);
    may_ask = true;
  }
  return started;
}

template <typename StopRequested>
std::size_t drive(Plan& plan, Runner& runner, StopRequested stop_requested) {
  return drive(plan, runner, stop_requested, [](Plan&) {});
}

}  // namespace granular::sweeps
