#pragma once
// The scheduling plan of a campaign, in the spirit of ninja's: pure bookkeeping of which runs
// are ready, in which order they start, what a completion changes. It knows nothing of physics,
// threads or the store; a Runner executes the tickets and feeds completions back, and drive()
// keeps the runner's slots busy until nothing is left to do.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace granular::sweeps {

// Where a run stands, as far as scheduling is concerned.
enum class RunState {
  pending,    // never started, or interrupted (a checkpoint may exist): ready
  running,    // handed to the runner in this plan
  finished,   // converged or unconverged: has its statistics
  failed,     // unstable or an error: ready again only with retry
  cancelled,  // never started again
};
const char* to_string(RunState state);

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
  // `runs` in the order they are to start: the store's claim order (store::RunListing::by_claim;
  // the plan has no order of its own, so that `granular run` starts runs in the order every
  // other claimer takes them). Runs listed twice (same id) are one run; the first description
  // wins. A run found `running` (a process that died holding it) is pending again.
  explicit Plan(std::vector<RunDescription> runs, PlanOptions options = {});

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
  bool waits(const RunDescription& run) const;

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
// Returns the number of tickets started.
template <typename StopRequested>
std::size_t drive(Plan& plan, Runner& runner, StopRequested stop_requested) {
  std::size_t started = 0, running = 0;
  bool stopping = false;
  for (;;) {
    if (!stopping && stop_requested()) {
      stopping = true;
      if (running > 0) runner.stop();
    }
    while (!stopping && running < runner.slots()) {
      auto ticket = plan.next();
      if (!ticket) break;
      runner.start(*ticket);
      ++started, ++running;
    }
    if (running == 0) break;
    Runner::Completion completion = runner.wait();
    --running;
    plan.complete(completion.id, completion.outcome);
  }
  return started;
}

}  // namespace granular::sweeps
