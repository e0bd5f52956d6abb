#include "sweeps/plan.hpp"

#include <algorithm>
#include <stdexcept>

namespace granular::sweeps {

Plan::Plan(std::vector<RunDescription> runs, PlanOptions options) : options_(options) {
  add(std::move(runs));
}

std::size_t Plan::add(std::vector<RunDescription> runs) {
  std::size_t added = 0;
  for (auto& run : runs) {
    if (const auto held = index_.find(run.id); held != index_.end()) {
      RunDescription& known = runs_[held->second];
      if (known.state == RunState::finished && run.state == RunState::pending) {
        known.state = RunState::pending;  // reopened by the store: it goes on
        ++added;
      }
      continue;
    }
    // A run still marked running belongs to a process that is gone: it resumes.
    if (run.state == RunState::running) run.state = RunState::pending;
    index_[run.id] = runs_.size();
    runs_.push_back(std::move(run));
    ++added;
  }
  return added;
}

// The planner's rule, on what this plan knows: a run it started is running under a lease that
// never expires, and a source that finished has handed its dependent a starting state.
bool Plan::is_ready(const RunDescription& run) const {
  sched::Candidate candidate;
  candidate.status = run.state;
  candidate.failures = run.attempts;
  candidate.warm_start = warm_start(run);
  return sched::is_ready(candidate, {.retry_failed = options_.retry_failed, .max_attempts = options_.max_attempts});
}

// Like an edge of ninja's graph: the run starts once what it starts after is settled. A failed
// source that will not be retried here is settled too (its dependent starts cold if it ended
// unstable; otherwise the store holds it back when it is claimed).
sched::WarmStart Plan::warm_start(const RunDescription& run) const {
  if (run.after.empty()) return sched::WarmStart::none;
  const auto it = index_.find(run.after);
  if (it == index_.end()) return sched::WarmStart::none;
  const RunDescription& source = runs_[it->second];
  if (source.state == RunState::finished) return sched::WarmStart::handed_over;
  if (source.state == RunState::failed && !is_ready(source)) return sched::WarmStart::source_gave_up;
  return sched::WarmStart::waiting;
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
