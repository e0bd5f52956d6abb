#pragma once
// One run's life in a process that writes the store itself (`granular run`, and the local
// workers of `granular serve`): claimed, executed, settled. Remote workers (`granular worker`)
// run the same executor with a RemoteSink, and the server settles for them over HTTP.
#include <atomic>
#include <chrono>
#include <functional>
#include <string>

#include "store/store.hpp"
#include "sweeps/run_executor.hpp"

namespace granular::sweeps {

struct LifecycleOptions {
  std::chrono::duration<double> checkpoint_interval{120};
  // Live strain and μ to the store (one row update) and "is the run still wanted?".
  std::chrono::duration<double> store_progress_interval{2};
};

// Who holds a local run: "<role>-<pid>/<index>", e.g. "serve-4711/2".
std::string local_worker_name(const std::string& role, int index);

// Executes a claimed run and settles it: a provenance record ("started", or "resumed at strain
// x"), live strain and μ in the store, checkpoints, the result or the failure. A run that is
// stopped or no longer wanted is given back (pending again, or cancelled if no active campaign
// wants it): no outcome leaves it `running`. `on_progress` sees every progress report.
ExecuteOutcome execute_claimed_run(store::SharedStore& store, store::ClaimedRun claimed,
                                   const std::atomic<bool>& stop, const LifecycleOptions& options,
                                   const std::function<void(const engine::Progress&)>& on_progress = {});

}  // namespace granular::sweeps
