#pragma once
// The RunSink of a remote worker: checkpoints go to the server (and renew the lease), a
// heartbeat renews it between checkpoints, and the finished state is kept in memory until the
// worker has delivered it. A server that does not answer never stops the simulation: it keeps
// computing, and its lease is renewed as soon as the server is back.
#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "server/backoff.hpp"
#include "server/work_client.hpp"
#include "sweeps/run_executor.hpp"

namespace granular::server {

// Repeats `call` while the server is unreachable, waiting as `backoff` says, until it answers
// or refuses, or `keep_trying()` turns false (then the last unreachable reply is returned).
template <class Call>
auto call_until_reached(Call call, Backoff& backoff, const std::function<bool()>& keep_trying) {
  for (;;) {
    auto reply = call();
    if (reply.reach != Reach::unreachable) {
      backoff.succeeded();
      return reply;
    }
    backoff.failed(Backoff::Clock::now());
    while (!backoff.ready(Backoff::Clock::now())) {
      if (!keep_trying()) return reply;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!keep_trying()) return reply;
  }
}

class RemoteSink : public sweeps::RunSink {
 public:
  // `worker_stopping`: the process got SIGTERM; `run_stop` is the executor's stop flag for this
  // run, raised when the worker stops or the server no longer wants the run.
  RemoteSink(WorkClient& client, WorkLease lease, const std::atomic<bool>& worker_stopping,
             std::atomic<bool>& run_stop, std::function<void(const std::string&)> log);

  bool checkpoint(double strain, std::span<const std::byte> state) override;
  bool progress(const engine::Progress& progress) override;
  void checkpoint_unusable(const std::string& why) override;
  void finished(const engine::Simulation& simulation) override;
  void failed(const std::string& message) override;

  // The server said the run is no longer this worker's (cancelled, or the lease was lost).
  bool abandoned() const { return abandoned_; }
  // The run's checkpoint did not restore: it started over.
  bool checkpoint_refused() const { return checkpoint_refused_; }
  // The last call of this run did not reach the server (the next answer is a recovery).
  bool server_lost() const { return server_lost_; }
  // Heartbeats come at most this often: three chances per lease.
  std::chrono::duration<double> renewal_interval() const { return lease_.lease_length / 3.0; }

  std::optional<std::vector<std::byte>> finished_state;  // the finished simulation's checkpoint
  std::optional<std::string> failure;

 private:
  void note_renewal(const Reply<Renewal>& reply, const char* what);

  WorkClient& client_;
  WorkLease lease_;
  const std::atomic<bool>& worker_stopping_;
  std::atomic<bool>& run_stop_;
  std::function<void(const std::string&)> log_;
  std::chrono::steady_clock::time_point last_renewal_ = std::chrono::steady_clock::now();
  bool abandoned_ = false;
  bool server_lost_ = false;
  bool checkpoint_refused_ = false;
};

}  // namespace granular::server
