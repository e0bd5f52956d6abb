#include "server/remote_sink.hpp"

#include <algorithm>

#include "engine/simulation.hpp"
#include "store/store.hpp"
#include "sweeps/progress_report.hpp"

namespace granular::server {

// The last checkpoint before a SIGTERM is worth waiting for (Slurm allows 60 s), but not forever.
constexpr std::chrono::seconds kFinalCheckpointPatience{20};
// After SIGTERM, a result or a release is still worth delivering for this long.
constexpr std::chrono::seconds kDeliveryPatienceAfterStop{20};

RemoteSink::RemoteSink(WorkClient& client, WorkLease lease,
                       const std::atomic<bool>& worker_stopping,
                       std::function<void(const std::string&)> log)
    : client_(client),
      lease_(std::move(lease)),
      worker_stopping_(worker_stopping),
      log_(std::move(log)) {}

std::chrono::duration<double> RemoteSink::report_interval(
    std::chrono::duration<double> live) const {
  return std::min(live, std::chrono::duration<double>(lease_.lease_length) / 3.0);
}

void RemoteSink::note_renewal(const Reply<Renewal>& reply, const char* what) {
  if (reply.reach == Reach::answered) {
    if (server_lost_)
      log_("server answers again; " + std::string(what) + " " + reply.value.outcome);
    server_lost_ = false;
    if (!reply.value.wanted && !abandoned_) {
      abandoned_ = true;
      log_(std::string(what) + ": " + reply.value.outcome +
           ", the run is no longer ours: abandoning it");
    }
    return;
  }
  if (!server_lost_ || reply.reach == Reach::refused)
    log_(std::string(what) + " not delivered: " + reply.error);
  server_lost_ = reply.reach == Reach::unreachable;
}

void RemoteSink::record_provenance(const std::string& note) {
  // One try: the record is worth less than the time a missing server would cost the run.
  note_renewal(
      client_.provenance(lease_, store::local_provenance(lease_.parameters.system.seed, note)),
      "provenance");
}

void RemoteSink::release() {
  deliver([&] { return client_.release(lease_); }, "release");
}

bool RemoteSink::checkpoint(double strain, std::span<const std::byte> state) {
  const double cpu_seconds = cpu_used_ - cpu_recorded_;
  Reply<Renewal> reply;
  if (worker_stopping_) {
    // The checkpoint another worker will continue from: retry while the server restarts.
    Backoff backoff(std::chrono::milliseconds(500), std::chrono::seconds(4));
    auto deadline = std::chrono::steady_clock::now() + kFinalCheckpointPatience;
    reply =
        call_until_reached([&] { return client_.checkpoint(lease_, strain, state, cpu_seconds); },
                           backoff, [&] { return std::chrono::steady_clock::now() < deadline; });
  } else {
    // One try: if the server is away the simulation goes on and the next checkpoint is sent.
    reply = client_.checkpoint(lease_, strain, state, cpu_seconds);
  }
  if (reply.reach == Reach::answered &&
      reply.value.outcome == store::to_string(store::WriteOutcome::stored))
    cpu_recorded_ = cpu_used_;
  last_attempt_ = std::chrono::steady_clock::now();
  note_renewal(reply, "checkpoint");
  return !abandoned_;
}

bool RemoteSink::progress(const engine::Progress& progress) {
  // While the server is away, one try per third of the lease (each try may wait for a timeout).
  const auto now = std::chrono::steady_clock::now();
  if (server_lost_ &&
      now - last_attempt_ < std::chrono::duration<double>(lease_.lease_length) / 3.0)
    return !abandoned_;
  last_attempt_ = now;
  note_renewal(client_.heartbeat(lease_, progress.strain, progress.mu, progress.mu_err),
               "heartbeat");
  return !abandoned_;
}

void RemoteSink::checkpoint_unusable(const std::string& why) {
  checkpoint_refused_ = true;
  log_("checkpoint of run " + lease_.run_id + " refused (" + why + "): started over");
  record_provenance("checkpoint did not restore (" + why + "); started over");
}

void RemoteSink::finished(const engine::Simulation& simulation) {
  // The run's line for the worker's log, as `granular run` prints it (issue 21, item 17).
  store::RunRecord run;
  run.run_id = lease_.run_id;
  run.parameters = lease_.parameters;
  const engine::RunResults results = simulation.results();
  run.state = store::state_of(results.status);
  run.strain = results.strain;
  run.statistics = results;
  run.cpu_seconds = cpu_used_;
  run.started_ms = 0;
  run.finished_ms = static_cast<std::int64_t>(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_).count());
  outcome_ = run.state;
  log_(sweeps::finished_run_line(run));
  const std::vector<std::byte> state = simulation.checkpoint();
  const double cpu_seconds = cpu_used_ - cpu_recorded_;
  deliver([&] { return client_.result(lease_, state, cpu_seconds); }, "result");
}

void RemoteSink::failed(const std::string& message) {
  outcome_ = store::RunState::failed;
  log_("run " + lease_.run_id.substr(0, 12) + " failed: " + message);
  deliver([&] { return client_.fail(lease_, message); }, "failure");
}

void RemoteSink::deliver(const std::function<Reply<Renewal>()>& call, const std::string& what) {
  // A final word that reaches a server the run had lost: say that it answers again.
  const bool was_lost = server_lost_;
  Backoff backoff(std::chrono::milliseconds(500), std::chrono::seconds(30));
  std::optional<std::chrono::steady_clock::time_point> deadline;
  auto reply = call_until_reached(call, backoff, [&] {
    if (!worker_stopping_) return true;
    if (!deadline) deadline = std::chrono::steady_clock::now() + kDeliveryPatienceAfterStop;
    return std::chrono::steady_clock::now() < *deadline;
  });
  if (reply.reach == Reach::answered)
    log_(std::string(was_lost ? "server answers again; " : "") + what + " of run " + lease_.run_id +
         ": " + reply.value.outcome);
  else
    log_(what + " of run " + lease_.run_id + " not delivered (" + reply.error + ")");
}

}  // namespace granular::server
