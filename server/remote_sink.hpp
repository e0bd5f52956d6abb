#pragma once
// The RunHolder of a remote worker (sweeps/run_lifecycle.hpp): the same lifecycle as a local
// run, held over HTTP. Provenance, checkpoints (which renew the lease) and heartbeats carrying
// the live strain and μ go to the server; the result, the failure or the release is delivered
// until the server takes it. A server that does not answer never stops the simulation: it keeps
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
#include "store/store.hpp"
#include "sweeps/run_lifecycle.hpp"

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

class RemoteSink : public sweeps::RunHolder {
 public:
  // `worker_stopping`: the process got SIGTERM (also the executor's stop flag): the last
  // checkpoint and the release are then tried for a limited time only.
  RemoteSink(WorkClient& client, WorkLease lease, const std::atomic<bool>& worker_stopping,
             std::function<void(const std::string&)> log);

  void record_provenance(const std::string& note) override;
  void release() override;
  void cpu_time_used(double seconds) override { cpu_used_ = seconds; }
  bool checkpoint(double strain, std::span<const std::byte> state) override;
  bool progress(const engine::Progress& progress) override;
  void checkpoint_unusable(const std::string& why) override;
  void finished(const engine::Simulation& simulation) override;
  void failed(const std::string& message) override;

  // The run's checkpoint did not restore: it started over.
  bool checkpoint_refused() const { return checkpoint_refused_; }
  // The thread CPU seconds the run's simulation used here (this claim), for the worker's summary.
  double cpu_seconds() const { return cpu_used_; }
  // How the run ended here (none: handed back or not ended), for the worker's summary.
  std::optional<store::RunState> outcome() const { return outcome_; }
  // How often the live progress goes to the server: every `live` (the dashboard's pace), and
  // at least three times per lease (each heartbeat renews it).
  std::chrono::duration<double> report_interval(std::chrono::duration<double> live) const;

 private:
  void note_renewal(const Reply<Renewal>& reply, const char* what);
  // Sends the final word about the run until the server takes it; after SIGTERM, for a while.
  void deliver(const std::function<Reply<Renewal>()>& call, const std::string& what);

  WorkClient& client_;
  WorkLease lease_;
  const std::atomic<bool>& worker_stopping_;
  std::function<void(const std::string&)> log_;
  std::chrono::steady_clock::time_point last_attempt_ = std::chrono::steady_clock::now();
  bool abandoned_ = false;
  bool server_lost_ = false;
  bool checkpoint_refused_ = false;
  std::optional<store::RunState> outcome_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  // This execution's CPU seconds (cpu_time_used) and how many of them the server stored: each
  // checkpoint and the result carry the difference, so one the server did not take is sent again.
  double cpu_used_ = 0, cpu_recorded_ = 0;
};

}  // namespace granular::server
