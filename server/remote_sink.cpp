#include "server/remote_sink.hpp"

#include <sstream>

#include "engine/simulation.hpp"

namespace granular::server {

// The last checkpoint before a SIGTERM is worth waiting for (Slurm allows 60 s), but not forever.
constexpr std::chrono::seconds kFinalCheckpointPatience{20};

RemoteSink::RemoteSink(WorkClient& client, WorkLease lease, const std::atomic<bool>& worker_stopping,
                       std::atomic<bool>& run_stop, std::function<void(const std::string&)> log)
    : client_(client), lease_(std::move(lease)), worker_stopping_(worker_stopping), run_stop_(run_stop),
      log_(std::move(log)) {}

void RemoteSink::note_renewal(const Reply<Renewal>& reply, const char* what) {
  if (reply.reach == Reach::answered) {
    last_renewal_ = std::chrono::steady_clock::now();
    if (server_lost_) log_("server answers again; " + std::string(what) + " " + reply.value.outcome);
    server_lost_ = false;
    if (!reply.value.wanted) {
      abandoned_ = true;
      run_stop_ = true;
      log_(std::string(what) + ": " + reply.value.outcome + ", the run is no longer ours: abandoning it");
    }
    return;
  }
  if (!server_lost_ || reply.reach == Reach::refused) log_(std::string(what) + " not delivered: " + reply.error);
  server_lost_ = reply.reach == Reach::unreachable;
}

bool RemoteSink::checkpoint(double strain, std::span<const std::byte> state) {
  Reply<Renewal> reply;
  if (worker_stopping_) {
    // The checkpoint another worker will continue from: retry while the server restarts.
    Backoff backoff(std::chrono::milliseconds(500), std::chrono::seconds(4));
    auto deadline = std::chrono::steady_clock::now() + kFinalCheckpointPatience;
    reply = call_until_reached([&] { return client_.checkpoint(lease_, strain, state); }, backoff,
                               [&] { return std::chrono::steady_clock::now() < deadline; });
  } else {
    // One try: if the server is away the simulation goes on and the next checkpoint is sent.
    reply = client_.checkpoint(lease_, strain, state);
  }
  note_renewal(reply, "checkpoint");
  return !abandoned_;
}

bool RemoteSink::progress(const engine::Progress& progress) {
  if (worker_stopping_) run_stop_ = true;
  if (std::chrono::steady_clock::now() - last_renewal_ < renewal_interval()) return !abandoned_;
  Reply<Renewal> reply = client_.heartbeat(lease_, progress.strain, progress.mu, progress.mu_err);
  // Unreachable: try again one interval later, not at every progress report.
  if (reply.reach != Reach::answered) last_renewal_ = std::chrono::steady_clock::now();
  note_renewal(reply, "heartbeat");
  return !abandoned_;
}

void RemoteSink::checkpoint_unusable(const std::string& why) {
  checkpoint_refused_ = true;
  log_("checkpoint of run " + lease_.run_id + " refused (" + why + "): started over");
}

void RemoteSink::finished(const engine::Simulation& simulation) { finished_state = simulation.checkpoint(); }

void RemoteSink::failed(const std::string& message) { failure = message; }

}  // namespace granular::server
