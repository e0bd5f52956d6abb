#pragma once
// The service's own workers: `jobs` threads, each claiming the next ready run from the store
// (in the claim order) and taking it through its lifecycle (sweeps/run_lifecycle.hpp). stop()
// checkpoints every running run, gives it back and returns once all threads have ended.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "store/store.hpp"

namespace granular {

struct LocalWorkerOptions {
  int jobs = 1;
  std::chrono::duration<double> checkpoint_interval{120};
  std::chrono::duration<double> progress_interval{2};  // live strain and μ to the store
  std::chrono::duration<double> idle_poll{2};  // how often an idle worker looks for new runs
};

class LocalWorkers {
 public:
  LocalWorkers(store::SharedStore& store, LocalWorkerOptions options);
  ~LocalWorkers();
  void start();
  void wake();  // new runs may be ready
  void stop();

 private:
  void work(int index);

  store::SharedStore& store_;
  LocalWorkerOptions options_;
  std::vector<std::thread> threads_;
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace granular
