#include "sweeps/campaign_runner.hpp"

#include "engine/schema/run_statuses.hpp"
#include "sweeps/run_lifecycle.hpp"

namespace granular::sweeps {

RunState plan_state(store::RunState state) {
  const auto& row = engine::schema::run_status(state);
  if (!row.terminal) return RunState::pending;  // running: left by a dead process
  if (row.measured) return RunState::finished;  // physics: not retried
  if (row.failure) return RunState::failed;
  return RunState::cancelled;
}

std::vector<RunDescription> describe_runs(const std::vector<store::RunRecord>& records) {
  std::vector<RunDescription> runs;
  runs.reserve(records.size());
  for (const auto& record : records) {
    RunState state = plan_state(record.state);
    runs.push_back({record.run_id, state, state == RunState::failed ? 1 : 0, record.warm_start_from});
  }
  return runs;
}

void ProgressBoard::update(const std::string& run_id, const engine::StatePoint& point,
                           const engine::Progress& progress) {
  std::lock_guard<std::mutex> lock(mutex_);
  runs_[run_id] = {run_id, point, progress};
}

void ProgressBoard::remove(const std::string& run_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  runs_.erase(run_id);
}

std::vector<LiveRun> ProgressBoard::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<LiveRun> out;
  for (const auto& [id, run] : runs_) out.push_back(run);
  return out;
}

CampaignExecutor::CampaignExecutor(store::SharedStore& store, std::int64_t campaign_id,
                                   ProgressBoard& board, CampaignRunOptions options)
    : store_(store), campaign_id_(campaign_id), board_(board), options_(options) {}

Outcome CampaignExecutor::operator()(const RunTicket& ticket, const std::atomic<bool>& stop) {
  if (stop) return Outcome::interrupted;
  store::ClaimRequest request;
  request.worker = local_worker_name("run", next_worker_++);
  request.campaign = campaign_id_;
  request.run_id = ticket.id;
  // The ticket's run is ready unless another process took it (this process is meant to be the
  // campaign's only claimer): that is a conflict, and the campaign stops.
  auto claimed = store_.with([&](store::Store& s) { return s.claim_next_run(request); });
  if (!claimed) {
    // A warm start whose source ended without a state for it (failed outside the physics, or
    // extended past the max_strain its identity names) waits: not a conflict.
    auto record = store_.with([&](store::Store& s) { return s.find_run(ticket.id); });
    if (record && record->state == store::RunState::pending && !record->warm_start_from.empty())
      return Outcome::failed;
    conflict_ = true;
    return Outcome::interrupted;
  }
  const engine::StatePoint point = claimed->parameters.point;
  LifecycleOptions lifecycle;
  lifecycle.checkpoint_interval = options_.checkpoint_interval;
  const ExecuteOutcome outcome = execute_claimed_run(
      store_, std::move(*claimed), stop, lifecycle,
      [&](const engine::Progress& progress) { board_.update(ticket.id, point, progress); });
  board_.remove(ticket.id);
  switch (outcome) {
    case ExecuteOutcome::finished: {
      auto record = store_.with([&](store::Store& s) { return s.find_run(ticket.id); });
      return record && record->state == store::RunState::unstable ? Outcome::failed : Outcome::finished;
    }
    case ExecuteOutcome::failed: return Outcome::failed;
    case ExecuteOutcome::interrupted:
    case ExecuteOutcome::abandoned:  // no campaign wants it any more (cancelled elsewhere)
      return Outcome::interrupted;
  }
  return Outcome::failed;
}

}  // namespace granular::sweeps
