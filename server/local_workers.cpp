#include "server/local_workers.hpp"

#include <algorithm>
#include <iostream>

#include "sweeps/run_lifecycle.hpp"

namespace granular {

LocalWorkers::LocalWorkers(store::SharedStore& store, LocalWorkerOptions options)
    : store_(store), options_(options) {}

LocalWorkers::~LocalWorkers() { stop(); }

void LocalWorkers::start() {
  if (options_.jobs <= 0) return;  // `serve --jobs 0`: remote workers only
  auto pool = std::make_unique<sweeps::ThreadPoolRunner>(
      static_cast<std::size_t>(options_.jobs),
      [this](const sweeps::RunTicket& ticket, const std::atomic<bool>& stop) { return execute(ticket, stop); },
      stopping_);
  {
    std::lock_guard<std::mutex> lock(mutex_);  // wake() may come from an HTTP thread at any time
    pool_ = std::move(pool);
  }
  dispatcher_ = std::thread([this] { dispatch(); });
}

void LocalWorkers::wake() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (pool_) pool_->interrupt_wait();
}

void LocalWorkers::stop() {
  stopping_ = true;
  wake();
  if (dispatcher_.joinable()) dispatcher_.join();  // it collects every running run first
  // Every run has ended, so no pool thread needs the mutex: joining them under it is safe.
  std::lock_guard<std::mutex> lock(mutex_);
  pool_.reset();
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

// Keeps every slot of the pool busy with a claimed run while any is ready; idle, it looks again
// every idle_poll or when woken. On stop, it waits for every running run to give its run back.
void LocalWorkers::dispatch() {
  const std::size_t slots = pool_->slots();
  std::vector<std::string> slot_runs(slots);  // the run each slot holds ("" when free)
  std::size_t running = 0;
  while (!stopping_) {
    retry_unrecorded_failures();
    bool nothing_ready = false;
    for (std::size_t slot = 0; slot < slots && !stopping_; ++slot) {
      if (!slot_runs[slot].empty()) continue;
      auto held = claim(slot);
      if (!held) {
        nothing_ready = true;
        break;
      }
      const sweeps::RunTicket ticket{held->claimed.lease.run_id, held->claimed.attempts};
      slot_runs[slot] = ticket.id;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        handed_.emplace(ticket.id, std::move(*held));
      }
      pool_->start(ticket);
      ++running;
    }
    if (nothing_ready && !stopping_ && options_.when_idle && options_.when_idle()) continue;
    if (auto completion = pool_->wait_for(options_.idle_poll)) {
      std::replace(slot_runs.begin(), slot_runs.end(), completion->id, std::string());
      --running;
    }
  }
  for (; running > 0; --running) pool_->wait();
}

std::optional<LocalWorkers::Held> LocalWorkers::claim(std::size_t slot) {
  store::ClaimRequest request;
  request.worker = sweeps::local_worker_name("serve", static_cast<int>(slot) + 1);
  try {
    auto claimed = store_.with([&](store::Store& s) { return s.claim_next_run(request); });
    last_claim_error_.clear();
    if (!claimed) return std::nullopt;
    return Held{std::move(*claimed), request.worker};
  } catch (const std::exception& e) {
    // Once per new error, not every idle poll of a full disk.
    if (e.what() != last_claim_error_)
      std::cerr << "serve: " << request.worker << ": cannot claim a run: " << e.what() << "\n";
    last_claim_error_ = e.what();
    return std::nullopt;
  }
}

sweeps::Outcome LocalWorkers::execute(const sweeps::RunTicket& ticket, const std::atomic<bool>& stop) {
  std::optional<Held> held;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = handed_.find(ticket.id);
    held.emplace(std::move(it->second));
    handed_.erase(it);
  }
  const store::LeaseRef lease = held->claimed.lease;
  sweeps::LifecycleOptions lifecycle;
  lifecycle.checkpoint_interval = options_.checkpoint_interval;
  lifecycle.live_progress_interval = options_.progress_interval;
  try {
    switch (sweeps::execute_claimed_run(store_, std::move(held->claimed), stop, lifecycle)) {
      case sweeps::ExecuteOutcome::finished: return sweeps::Outcome::finished;
      case sweeps::ExecuteOutcome::failed: return sweeps::Outcome::failed;
      case sweeps::ExecuteOutcome::interrupted:
      case sweeps::ExecuteOutcome::abandoned: return sweeps::Outcome::interrupted;
    }
  } catch (const std::exception& e) {
    // The run's own failures are recorded inside; this is the store failing under it (a full
    // disk, an I/O error), which must not end the worker and with it the service.
    const std::string reason = std::string("the database failed while running it: ") + e.what();
    if (!record_failure(store_, held->worker, lease, reason, /*first_try=*/true)) {
      std::lock_guard<std::mutex> lock(mutex_);
      unrecorded_.push_back({lease, reason, held->worker});
    }
  }
  return sweeps::Outcome::failed;
}

void LocalWorkers::retry_unrecorded_failures() {
  std::vector<Unrecorded> pending;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending.swap(unrecorded_);
  }
  std::erase_if(pending, [&](const Unrecorded& run) {
    return record_failure(store_, run.worker, run.lease, run.reason, /*first_try=*/false);
  });
  std::lock_guard<std::mutex> lock(mutex_);
  unrecorded_.insert(unrecorded_.end(), pending.begin(), pending.end());
}

}  // namespace granular
