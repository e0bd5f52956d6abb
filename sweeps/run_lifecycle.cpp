#include "sweeps/run_lifecycle.hpp"

#include <unistd.h>

#include "sweeps/store_sink.hpp"

namespace granular::sweeps {

std::string local_worker_name(const std::string& role, int index) {
  return role + "-" + std::to_string(getpid()) + "/" + std::to_string(index);
}

ExecuteOutcome execute_claimed_run(store::SharedStore& store, store::ClaimedRun claimed,
                                   const std::atomic<bool>& stop, const LifecycleOptions& options,
                                   const std::function<void(const engine::Progress&)>& on_progress) {
  const store::LeaseRef lease = claimed.lease;
  std::optional<std::vector<std::byte>> checkpoint;
  std::string note = "started";
  if (claimed.checkpoint) {
    note = "resumed at strain " + std::to_string(claimed.checkpoint->strain);
    checkpoint = std::move(claimed.checkpoint->data);
  }
  store.with([&](store::Store& s) {
    s.add_provenance(lease.run_id, store::local_provenance(claimed.parameters.system.seed, note));
  });

  StoreSink sink(store, lease, claimed.parameters);
  sink.on_progress = on_progress;
  sink.store_progress_interval = options.store_progress_interval;
  ExecuteOptions execute;
  execute.checkpoint_interval = options.checkpoint_interval;
  const ExecuteOutcome outcome = execute_run(claimed.parameters, std::move(checkpoint), sink, stop, execute);
  // finished and failed were settled by the sink (finish_run, fail_run).
  if (outcome == ExecuteOutcome::interrupted || outcome == ExecuteOutcome::abandoned)
    store.with([&](store::Store& s) { return s.release_run(lease); });
  return outcome;
}

}  // namespace granular::sweeps
