#pragma once
// Executes one run from wherever it stands (nothing, a prepared packing, or a checkpoint) until
// it finishes, fails, or is asked to stop, checkpointing every few minutes of wall time. The
// same loop serves `granular run`, the local workers of `granular serve` and remote
// `granular worker`s; only the RunSink differs (the store directly, or the server over HTTP).
#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/simulation.hpp"

namespace granular::sweeps {

// Where a run's progress goes.
class RunSink {
 public:
  virtual ~RunSink() = default;
  // A packing prepared earlier with the same preparation (engine::preparation_text, engine/identity.hpp), if any: the
  // run then skips preparation.
  virtual std::optional<std::vector<std::byte>> prepared_packing() { return std::nullopt; }
  // Called once when this run prepared a packing itself, so later runs can reuse it.
  virtual void packing_prepared(std::span<const std::byte> /*packing*/) {}
  // Saves the state; returns false when the run is no longer wanted (cancelled, lease lost):
  // the executor then stops without a result.
  virtual bool checkpoint(double strain, std::span<const std::byte> state) = 0;
  // Live progress (strain, μ), every `report_interval`. Returns false when the run is no longer
  // wanted: the executor then checkpoints and stops (abandoned).
  virtual bool progress(const engine::Progress& /*progress*/) { return true; }
  // The thread CPU seconds this execution's simulation has used so far (restore or preparation,
  // the steps, the checkpoints' serialisation; not the sink's own writes), told before each
  // checkpoint() and before finished(): a sink records, with that write, what it has not yet.
  virtual void cpu_time_used(double /*seconds*/) {}
  // The checkpoint the run was to continue from did not restore (`why`): it starts over.
  virtual void checkpoint_unusable(const std::string& /*why*/) {}
  // The run ended (converged, unconverged or unstable): store its results.
  virtual void finished(const engine::Simulation& simulation) = 0;
  // The run could not go on (exception outside the physics).
  virtual void failed(const std::string& message) = 0;
};

struct ExecuteOptions {
  std::chrono::duration<double> checkpoint_interval{120};
  std::chrono::duration<double> report_interval{2};  // between two sink.progress() calls
  // Sees the progress after every chunk (a live display; must be cheap).
  std::function<void(const engine::Progress&)> on_progress;
  std::uint64_t steps_per_chunk = 2000;  // between two looks at the clock and the stop flag
};

enum class ExecuteOutcome {
  finished,     // results handed to the sink
  failed,       // sink.failed() was called
  interrupted,  // stop requested: checkpoint saved, the run can continue later
  abandoned,    // the sink said the run is no longer wanted (a checkpoint was offered first)
};

// `checkpoint`: continue from it if present (a blob that does not restore is reported to
// sink.checkpoint_unusable and the run starts over from its packing).
ExecuteOutcome execute_run(const engine::RunParameters& parameters,
                           std::optional<std::vector<std::byte>> checkpoint, RunSink& sink,
                           const std::atomic<bool>& stop_requested, const ExecuteOptions& options = {});

}  // namespace granular::sweeps
