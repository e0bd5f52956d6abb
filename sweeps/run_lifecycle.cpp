#include "sweeps/run_lifecycle.hpp"

#include <unistd.h>

#include "sweeps/store_sink.hpp"

namespace granular::sweeps {

std::string local_worker_name(const std::string& role, int index) {
  return role + "-" + std::to_string(getpid()) + "/" + std::to_string(index);
}

ExecuteOutcome execute_claimed_run(
    const engine::RunParameters& parameters, std::optional<store::Checkpoint> checkpoint,
    RunHolder& holder, const std::atomic<bool>& stop, const LifecycleOptions& options,
    const std::function<void(const engine::Progress&)>& on_progress) {
  std::optional<std::vector<std::byte>> state;
  std::string note = "started";
  if (checkpoint) {
    note = "resumed at strain " + std::to_string(checkpoint->strain);
    state = std::move(checkpoint->data);
  }
  holder.record_provenance(note);

  ExecuteOptions execute;
  execute.checkpoint_interval = options.checkpoint_interval;
  execute.report_interval = options.live_progress_interval;
  execute.on_progress = on_progress;
  const ExecuteOutcome outcome = execute_run(parameters, std::move(state), holder, stop, execute);
  // finished and failed were settled by the holder (RunSink::finished, RunSink::failed).
  if (outcome == ExecuteOutcome::interrupted || outcome == ExecuteOutcome::abandoned)
    holder.release();
  return outcome;
}

ExecuteOutcome execute_claimed_run(
    store::SharedStore& store, store::ClaimedRun claimed, const std::atomic<bool>& stop,
    const LifecycleOptions& options,
    const std::function<void(const engine::Progress&)>& on_progress) {
  StoreSink sink(store, claimed.lease, claimed.parameters);
  return execute_claimed_run(claimed.parameters, std::move(claimed.checkpoint), sink, stop, options,
                             on_progress);
}

}  // namespace granular::sweeps
