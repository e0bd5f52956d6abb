#include "sched/planner.hpp"

#include <tuple>

namespace granular::sched {

namespace {

bool status_allows_a_start(const Candidate& run, const Rules& rules) {
  switch (run.status) {
    case Status::pending: return true;
    case Status::running: return run.lease_expires_ms && *run.lease_expires_ms <= rules.now_ms;
    case Status::failed: return rules.retry_failed && run.failures < rules.max_attempts;
    case Status::finished:
    case Status::cancelled: return false;
  }
  return false;
}

}  // namespace

const char* to_string(Status status) {
  switch (status) {
    case Status::pending: return "pending";
    case Status::running: return "running";
    case Status::finished: return "finished";
    case Status::failed: return "failed";
    case Status::cancelled: return "cancelled";
  }
  return "?";
}

bool is_ready(const Candidate& run, const Rules& rules) {
  return run.wanted && run.warm_start != WarmStart::waiting && status_allows_a_start(run, rules);
}

bool claim_order(const OrderKey& a, const OrderKey& b) {
  return std::tie(b.priority, a.cost, a.id) < std::tie(a.priority, b.cost, b.id);
}

std::optional<std::size_t> choose(std::span<const Candidate> runs, const Rules& rules) {
  std::optional<std::size_t> best;
  for (std::size_t k = 0; k < runs.size(); ++k)
    if (is_ready(runs[k], rules) && (!best || claim_order(runs[k], runs[*best]))) best = k;
  return best;
}

}  // namespace granular::sched
