#pragma once
// The service's own workers: a policy over the one pool (sweeps::ThreadPoolRunner). While the
// pool has a free slot, the dispatcher claims the next ready run from the store (the one planner
// chooses it: Store::claim_next_run) and hands it to the pool, which takes it through its
// lifecycle (sweeps/run_lifecycle.hpp). stop() checkpoints every running run, gives it back and
// returns once all of them have ended.
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "store/store.hpp"
#include "sweeps/thread_pool_runner.hpp"

namespace granular {

struct LocalWorkerOptions {
  int jobs = 1;
  std::chrono::duration<double> checkpoint_interval{120};
  std::chrono::duration<double> progress_interval{2};  // live strain and μ to the store
  std::chrono::duration<double> idle_poll{2};  // how often an idle worker looks for new runs
  // Asked when a slot is free and no run is ready (at most once per idle_poll or wake-up): may
  // add runs (a campaign's refinement round, server/campaign_refinement.hpp); true if it did,
  // and the dispatcher claims again at once. Empty: nothing is asked.
  std::function<bool()> when_idle;
};

class LocalWorkers {
 public:
  LocalWorkers(store::SharedStore& store, LocalWorkerOptions options);
  ~LocalWorkers();
  void start();
  void wake();  // new runs may be ready
  void stop();

 private:
  struct Held {  // a claimed run on its way from the dispatcher to a pool thread
    store::ClaimedRun claimed;
    std::string worker;
  };
  void dispatch();
  std::optional<Held> claim(std::size_t slot);
  sweeps::Outcome execute(const sweeps::RunTicket& ticket, const std::atomic<bool>& stop);
  void retry_unrecorded_failures();

  store::SharedStore& store_;
  LocalWorkerOptions options_;
  std::atomic<bool> stopping_{false};
  std::unique_ptr<sweeps::ThreadPoolRunner> pool_;
  std::thread dispatcher_;
  std::mutex mutex_;
  std::map<std::string, Held> handed_;  // by run id, until a pool thread takes it
  // Runs stopped by a fault of the store whose failure it could not record yet.
  struct Unrecorded {
    store::LeaseRef lease;
    std::string reason, worker;
  };
  std::vector<Unrecorded> unrecorded_;
  std::string last_claim_error_;  // the dispatcher's, said once per new error
};

}  // namespace granular
