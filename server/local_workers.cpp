#include "server/local_workers.hpp"

#include <iostream>
#include <string>
#include <utility>
#include <vector>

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

namespace {

// Marks the run failed with `reason`; false when the store cannot take even that write (the disk
// is still full), said on stderr the first time (`first_try`), not on every later retry.
bool record_failure(store::SharedStore& store, const std::string& worker,
                    const store::LeaseRef& lease, const std::string& reason, bool first_try) {
  try {
    store.with([&](store::Store& s) { s.fail_run(lease, reason); });
    std::cerr << "serve: " << worker << ": run " << lease.run_id << " failed: " << reason << "\n";
    return true;
  } catch (const std::exception& e) {
    if (first_try)
      std::cerr << "serve: " << worker << ": run " << lease.run_id << " stopped (" << reason
                << ") and cannot be marked failed yet (" << e.what()
                << "); retried while this server runs, else it resumes from its last checkpoint at "
                   "the next start\n";
    return false;
  }
}

}  // namespace

void LocalWorkers::work(int index) {
  store::ClaimRequest request;
  request.worker = sweeps::local_worker_name("serve", index + 1);
  sweeps::LifecycleOptions lifecycle;
  lifecycle.checkpoint_interval = options_.checkpoint_interval;
  lifecycle.live_progress_interval = options_.progress_interval;
  // Runs stopped by a fault of the store whose failure it could not record yet.
  std::vector<std::pair<store::LeaseRef, std::string>> unrecorded;
  std::string last_claim_error;
  while (!stopping_) {
    std::erase_if(unrecorded, [&](const auto& run) {
      return record_failure(store_, request.worker, run.first, run.second, /*first_try=*/false);
    });
    std::optional<store::ClaimedRun> claimed;
    try {
      claimed = store_.with([&](store::Store& s) { return s.claim_next_run(request); });
      last_claim_error.clear();
    } catch (const std::exception& e) {
      // Once per new error, not every idle poll of a full disk.
      if (e.what() != last_claim_error)
        std::cerr << "serve: " << request.worker << ": cannot claim a run: " << e.what() << "\n";
      last_claim_error = e.what();
    }
    if (!claimed) {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_for(lock, options_.idle_poll, [this] { return stopping_.load(); });
      continue;
    }
    const store::LeaseRef lease = claimed->lease;
    try {
      sweeps::execute_claimed_run(store_, std::move(*claimed), stopping_, lifecycle);
    } catch (const std::exception& e) {
      // The run's own failures are recorded inside; this is the store failing under it (a full
      // disk, an I/O error), which must not end the thread and with it the service.
      const std::string reason = std::string("the database failed while running it: ") + e.what();
      if (!record_failure(store_, request.worker, lease, reason, /*first_try=*/true))
        unrecorded.emplace_back(lease, reason);
    }
  }
}

}  // namespace granular
