#include "server/local_workers.hpp"

#include <iostream>

#include "sweeps/run_lifecycle.hpp"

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
  request.worker = sweeps::local_worker_name("serve", index + 1);
  sweeps::LifecycleOptions lifecycle;
  lifecycle.checkpoint_interval = options_.checkpoint_interval;
  lifecycle.live_progress_interval = options_.progress_interval;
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
    sweeps::execute_claimed_run(store_, std::move(*claimed), stopping_, lifecycle);
  }
}

}  // namespace granular
