#include "sweeps/run_executor.hpp"

#include "sweeps/thread_cpu_time.hpp"

namespace granular::sweeps {
namespace {

using Clock = std::chrono::steady_clock;

engine::Simulation start_simulation(const engine::RunParameters& parameters,
                                    std::optional<std::vector<std::byte>>& checkpoint, RunSink& sink) {
  if (checkpoint) {
    try {
      engine::Simulation restored = engine::Simulation::restore(*checkpoint);
      // The run may have been extended since the checkpoint was taken (extend, or a campaign
      // asking for more strain): continue to the larger max_strain.
      if (parameters.convergence.max_strain > restored.parameters().convergence.max_strain)
        restored.extend(parameters.convergence.max_strain);
      return restored;
    } catch (const engine::CheckpointError& e) {
      sink.checkpoint_unusable(e.what());
    }
  }
  if (auto packing = sink.prepared_packing()) {
    try {
      return engine::Simulation(parameters, *packing);
    } catch (const engine::CheckpointError&) {
      // A damaged cached packing: prepare again.
    }
  }
  return engine::Simulation(parameters);
}

}  // namespace

ExecuteOutcome execute_run(const engine::RunParameters& parameters,
                           std::optional<std::vector<std::byte>> checkpoint, RunSink& sink,
                           const std::atomic<bool>& stop_requested, const ExecuteOptions& options) {
  // The thread CPU seconds spent inside the engine (the sinks' writes are not the run's cost).
  double simulation_cpu = 0;
  const auto timed = [&](auto&& work) {
    const double before = thread_cpu_seconds();
    auto result = work();
    simulation_cpu += thread_cpu_seconds() - before;
    return result;
  };
  try {
    engine::Simulation simulation =
        timed([&] { return start_simulation(parameters, checkpoint, sink); });
    // The sink hears the CPU time so far with every checkpoint (and the result).
    const auto save = [&](double strain) {
      const std::vector<std::byte> state = timed([&] { return simulation.checkpoint(); });
      sink.cpu_time_used(simulation_cpu);
      return sink.checkpoint(strain, state);
    };
    bool was_preparing = simulation.progress().phase == engine::Phase::preparing;
    Clock::time_point last_checkpoint = Clock::now(), last_report = Clock::time_point{};
    while (!simulation.done()) {
      if (stop_requested.load()) {
        save(simulation.progress().strain);
        return ExecuteOutcome::interrupted;
      }
      engine::Progress progress =
          timed([&] { return simulation.advance(options.steps_per_chunk); });
      if (was_preparing && progress.phase != engine::Phase::preparing) {
        was_preparing = false;
        sink.packing_prepared(simulation.prepared_packing());
      }
      if (options.on_progress) options.on_progress(progress);
      Clock::time_point now = Clock::now();
      if (now - last_report >= options.report_interval) {
        if (!sink.progress(progress)) {
          // Not wanted any more (cancelled): keep the state, should the campaign be resumed.
          if (!simulation.done()) save(progress.strain);
          return ExecuteOutcome::abandoned;
        }
        last_report = now;
      }
      if (!simulation.done() && now - last_checkpoint >= options.checkpoint_interval) {
        if (!save(progress.strain)) return ExecuteOutcome::abandoned;
        last_checkpoint = now;
      }
    }
    if (options.on_progress) options.on_progress(simulation.progress());
    sink.progress(simulation.progress());
    // An unconverged run may be extended later, and any run may be the source of a warm start
    // created later (sweeps/warm_start_handover.hpp): keep its end state.
    if (simulation.progress().status != engine::RunStatus::unstable)
      save(simulation.progress().strain);
    sink.cpu_time_used(simulation_cpu);
    sink.finished(simulation);
    return ExecuteOutcome::finished;
  } catch (const engine::ParameterError& e) {
    sink.failed(std::string("bad parameters: ") + e.what());
  } catch (const std::exception& e) {
    sink.failed(e.what());
  }
  return ExecuteOutcome::failed;
}

}  // namespace granular::sweeps
