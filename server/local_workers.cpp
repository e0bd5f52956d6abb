#include "server/local_workers.hpp"

#include <iostream>
#include <unistd.h>

#include "sweeps/run_executor.hpp"
#include "sweeps/store_sink.hpp"

namespace granular {

LocalWorkers::LocalWorkers(store::SharedStore& store, LocalWorkerOptions options)
    : store_(store), options_(options) {}

LocalWorkers::~LocalWorkers() { stop(); }

void LocalWorkers::start() {
  for (int k = 0; k < options_.jobs; ++k) threads_.emplace_back([this, k] { work(k); });
}

void LocalWorkers::wake() { wake_.notify_all(); }

void LocalWorkers::stop() {
  stopping_ = true;
  wake_.notify_all();
  for (auto& thread : threads_)
    if (thread.joinable()) thread.join();
  threads_.clear();
}

void LocalWorkers::work(int index) {
  store::ClaimRequest request;
  request.worker = "local-" + std::to_string(getpid()) + "/" + std::to_string(index + 1);
  sweeps::ExecuteOptions execute;
  execute.checkpoint_interval = options_.checkpoint_interval;
  while (!stopping_) {
    std::optional<store::ClaimedRun> claimed;
    try {
      claimed = store_.with([&](store::Store& s) { return s.claim_next_run(request); });
    } catch (const std::exception& e) {
      std::cerr << "serve: " << request.worker << ": cannot claim a run: " << e.what() << "\n";
    }
    if (!claimed) {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_for(lock, options_.idle_poll, [this] { return stopping_.load(); });
      continue;
    }
    sweeps::StoreSink sink(store_, claimed->lease, claimed->parameters);
    std::optional<std::vector<std::byte>> checkpoint;
    if (claimed->checkpoint) checkpoint = std::move(claimed->checkpoint->data);
    std::string restore_error;
    sweeps::ExecuteOutcome outcome =
        sweeps::execute_run(claimed->parameters, std::move(checkpoint), sink, stopping_, execute, &restore_error);
    // Stopped with a checkpoint: give the run back so it is pending for whoever comes next.
    if (outcome == sweeps::ExecuteOutcome::interrupted)
      store_.with([&](store::Store& s) { return s.release_run(claimed->lease); });
    if (!restore_error.empty())
      std::cerr << "serve: run " << claimed->lease.run_id << ": checkpoint did not restore (" << restore_error
                << "), started over\n";
  }
}

}  // namespace granular
