#pragma once
// One run's life once it is claimed, the same in every process that executes runs: a provenance
// record, executed (checkpoints, live strain and μ), settled. `granular run` and the local
// workers of `granular serve` hold their runs in the store itself (StoreSink); a remote
// `granular worker` holds them over HTTP (server/remote_sink.hpp). They differ only in the
// RunHolder: how they record, report and settle. No outcome leaves a run `running`.
#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include "store/store.hpp"
#include "sweeps/run_executor.hpp"

namespace granular::sweeps {

// Whoever holds a claimed run: where its checkpoints, progress and end go (RunSink), plus the
// two records the lifecycle makes itself. finished() and failed() settle the run.
class RunHolder : public RunSink {
 public:
  // One provenance record: this build on this host, the run's seed, and `note` ("started",
  // "resumed at strain 3.2").
  virtual void record_provenance(const std::string& note) = 0;
  // Gives the run back (stopped, or no longer wanted): pending again with its checkpoint, or
  // cancelled if no active campaign wants it.
  virtual void release() = 0;
};

struct LifecycleOptions {
  std::chrono::duration<double> checkpoint_interval{120};
  // Live strain and μ to the holder (and "is the run still wanted?"): the dashboard's progress
  // between checkpoints.
  std::chrono::duration<double> live_progress_interval{2};
};

// Who holds a local run: "<role>-<pid>/<index>", e.g. "serve-4711/2".
std::string local_worker_name(const std::string& role, int index);

// Executes a claimed run from `checkpoint` (if any) and settles it through `holder`: the result
// or the failure, or released when `stop` is raised or the holder says the run is no longer
// wanted. `on_progress` (a live display) sees the progress after every chunk of steps.
ExecuteOutcome execute_claimed_run(
    const engine::RunParameters& parameters, std::optional<store::Checkpoint> checkpoint,
    RunHolder& holder, const std::atomic<bool>& stop, const LifecycleOptions& options,
    const std::function<void(const engine::Progress&)>& on_progress = {});

// The same for a run claimed from the store by this process (`granular run`, `granular serve`):
// held by a StoreSink.
ExecuteOutcome execute_claimed_run(
    store::SharedStore& store, store::ClaimedRun claimed, const std::atomic<bool>& stop,
    const LifecycleOptions& options,
    const std::function<void(const engine::Progress&)>& on_progress = {});

}  // namespace granular::sweeps
