#include "sweeps/plan.hpp"

#include <algorithm>
#include <stdexcept>

namespace granular::sweeps {

const char* to_string(RunState state) {
  switch (state) {
    case RunState::pending: return "pending";
    case RunState::running: return "running";
    case RunState::finished: return "finished";
    case RunState::failed: return "failed";
    case RunState::cancelled: return "cancelled";
  }
  return "?";
}

Plan::Plan(std::vector<RunDescription> runs, PlanOptions options) : options_(options) {
  for (auto& run : runs) {
    if (index_.count(run.id)) continue;
    // A run still marked running belongs to a process that is gone: it resumes.
    if (run.state == RunState::running) run.state = RunState::pending;
    index_[run.id] = runs_.size();
    runs_.push_back(std::move(run));
  }
}

bool Plan::is_ready(const RunDescription& run) const {
  if (waits(run)) return false;
  if (run.state == RunState::pending) return true;
  return run.state == RunState::failed && options_.retry_failed &&
         run.attempts < options_.max_attempts;
}

// Like an edge of ninja's graph: the run starts once what it starts after is settled.
bool Plan::waits(const RunDescription& run) const {
  if (run.after.empty()) return false;
  const auto it = index_.find(run.after);
  if (it == index_.end()) return false;
  const RunDescription& source = runs_[it->second];
  if (source.state == RunState::finished) return false;
  // A failed source that will not be retried here is settled (its dependent starts cold if it
  // ended unstable: the store decides).
  return !(source.state == RunState::failed && !is_ready(source));
}

std::optional<RunTicket> Plan::next() {
  const auto first = std::find_if(runs_.begin(), runs_.end(), [this](const RunDescription& run) { return is_ready(run); });
  if (first == runs_.end()) return std::nullopt;
  first->state = RunState::running;
  return RunTicket{first->id, first->attempts + 1};
}

void Plan::complete(const std::string& id, Outcome outcome) {
  auto it = index_.find(id);
  if (it == index_.end()) throw std::logic_error("completion of unknown run " + id);
  RunDescription& run = runs_[it->second];
  if (run.state != RunState::running) throw std::logic_error("completion of run " + id + " that is not running");
  switch (outcome) {
    case Outcome::finished: run.state = RunState::finished; break;
    case Outcome::failed:
      run.state = RunState::failed;
      ++run.attempts;
      break;
    case Outcome::interrupted: run.state = RunState::pending; break;
  }
}

bool Plan::done() const {
  return std::none_of(runs_.begin(), runs_.end(), [this](const RunDescription& run) {
    return run.state == RunState::running || is_ready(run);
  });
}

PlanCounts Plan::counts() const {
  PlanCounts counts;
  counts.total = runs_.size();
  for (const auto& run : runs_) {
    switch (run.state) {
      case RunState::pending: ++counts.pending; break;
      case RunState::running: ++counts.running; break;
      case RunState::finished: ++counts.finished; break;
      case RunState::failed: ++counts.failed; break;
      case RunState::cancelled: ++counts.cancelled; break;
    }
  }
  return counts;
}

const RunDescription& Plan::run(const std::string& id) const {
  auto it = index_.find(id);
  if (it == index_.end()) throw std::logic_error("unknown run " + id);
  return runs_[it->second];
}

}  // namespace granular::sweeps
